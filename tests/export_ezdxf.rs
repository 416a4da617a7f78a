//! The DXF files of a whole export (every type and every sheet) read by a real third-party reader:
//! ezdxf's audit finds no error and makes no fix, every handle is unique, the drawing is metric with
//! real extents (issue "cuttable by construction"). `.ci/test` installs ezdxf; elsewhere the test
//! says so and passes when Python or ezdxf is missing, unless `WANGFAB_REQUIRE_EZDXF` is set.

mod common;
mod export_support;

use std::process::Command;

use export_support::PLAN;
use wangfab::export::fab::{ExportOptions, export};

#[test]
fn ezdxf_audits_every_dxf_of_an_export_clean() {
    let dir = tempfile::tempdir().unwrap();
    let report = export(&PLAN, dir.path(), &ExportOptions::default()).unwrap();
    assert!(!report.sheets.is_empty());
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/export_support/ezdxf_audit.py");
    let required = std::env::var_os("WANGFAB_REQUIRE_EZDXF").is_some();
    let out = match Command::new("python3").arg(script).arg(dir.path()).output() {
        Ok(out) => out,
        Err(e) if !required => {
            eprintln!("skipped: no python3 ({e})");
            return;
        }
        Err(e) => panic!("python3: {e}"),
    };
    let text = String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    if out.status.code() == Some(3) && !required {
        eprintln!("skipped: {text}");
        return;
    }
    assert!(out.status.success(), "{text}");
    let files = report.types.len() + report.sheets.len();
    assert!(text.contains(&format!("audited {files} DXF files, 0 with problems")), "{text}");
}
