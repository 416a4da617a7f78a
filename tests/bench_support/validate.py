"""Validates a `wangfab bench --json` report against bench.schema.json with the jsonschema
package (a third-party validator). Exit 3 when jsonschema is missing."""
import json
import pathlib
import sys

try:
    import jsonschema
except ImportError as e:
    print(f"jsonschema is not installed: {e}")
    sys.exit(3)

schema = json.loads((pathlib.Path(__file__).parent / "bench.schema.json").read_text())
report = json.loads(pathlib.Path(sys.argv[1]).read_text())
jsonschema.validators.validator_for(schema).check_schema(schema)
errors = sorted(jsonschema.Draft202012Validator(schema).iter_errors(report), key=lambda e: list(e.path))
for e in errors:
    print(f"{list(e.path)}: {e.message}")
if errors:
    sys.exit(1)
print(f"valid: {len(report['results'])} results")
