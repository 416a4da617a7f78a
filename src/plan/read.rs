//! Reading a plan document: parsed, then checked by [`validate`], so what a caller gets is a plan
//! the rest of the library can trust; the text is read up to [`MAX_DOCUMENT`] bytes.

use std::io::Read;
use std::path::Path;

use super::{Plan, validate};
use crate::input::{MAX_DOCUMENT, read_document, read_text};
use crate::{Error, Invalid};

impl Plan {
    /// Parses and validates a plan document.
    pub fn from_json(text: &str) -> Result<Plan, Invalid> {
        let plan: Plan = serde_json::from_str(text)
            .map_err(|e| Invalid(format!("not a plan: {}", crate::one_line(&e.to_string()))))?;
        validate(&plan).map_err(|e| Invalid(format!("invalid plan: {e}")))?;
        Ok(plan)
    }

    /// Reads (at most [`MAX_DOCUMENT`] bytes), parses and validates a plan document.
    pub fn from_reader(reader: impl Read) -> Result<Plan, Invalid> {
        Plan::from_json(&read_text(reader, MAX_DOCUMENT).map_err(|e| Invalid(e.to_string()))?)
    }

    /// The plan in the file at `path`; the error names the file.
    pub fn open(path: &Path) -> Result<Plan, Error> {
        let text = read_document(path)?;
        Plan::from_json(&text).map_err(|e| Error::Input { path: path.to_path_buf(), why: e.0 })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn documents_that_are_not_valid_plans_say_which_check_failed() {
        assert!(Plan::from_json("{ not json").unwrap_err().0.starts_with("not a plan"));
        let other = r#"{"format": "wangfab-plan/1"}"#;
        assert!(Plan::from_json(other).unwrap_err().0.starts_with("not a plan"));
        let e = Plan::open(Path::new("/nonexistent/plan.json")).unwrap_err().to_string();
        assert!(e.starts_with("/nonexistent/plan.json: "), "{e}");
    }
}
