"""Audits every DXF under the folders given with ezdxf (a third-party reader): prints one line per
file with an error or a fix and exits 1 if there is any, 3 if ezdxf is not installed."""
import sys
from pathlib import Path

try:
    import ezdxf
except ImportError:
    print("ezdxf is not installed (pip install ezdxf)")
    sys.exit(3)

files = sorted(f for d in sys.argv[1:] for f in Path(d).rglob("*.dxf"))
bad = 0
for f in files:
    doc = ezdxf.readfile(f)
    audit = doc.audit()
    handles = [e.dxf.handle for e in doc.entitydb.values()]
    problems = [f"error {e.code}: {e.message}" for e in audit.errors]
    problems += [f"fix {e.code}: {e.message}" for e in audit.fixes]
    if len(set(handles)) != len(handles):
        problems.append("duplicate handles")
    if doc.header.get("$MEASUREMENT", 0) != 1 or doc.header.get("$INSUNITS", 0) != 4:
        problems.append("not metric millimetres")
    lo, hi = doc.header.get("$EXTMIN", (0, 0, 0)), doc.header.get("$EXTMAX", (0, 0, 0))
    if not (hi[0] > lo[0] and hi[1] > lo[1]):
        problems.append(f"empty extents {lo} {hi}")
    if problems:
        bad += 1
        print(f"{f}: " + "; ".join(problems[:8]))
print(f"ezdxf {ezdxf.__version__}: audited {len(files)} DXF files, {bad} with problems")
sys.exit(1 if bad or not files else 0)
