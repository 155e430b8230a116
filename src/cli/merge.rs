//! `strahl merge`: parts of a picture joined into the whole.

use super::{Failure, Role, check_paths};
use crate::Limits;
use crate::image::{self, OutputFormat};
use std::path::{Path, PathBuf};

/// `strahl merge`: the parts checked to belong together and to cover the
/// picture once, joined, and written.
pub(super) fn run_merge(
    output: &Path,
    parts: &[PathBuf],
    limits: &Limits,
    quiet: bool,
) -> Result<(), Failure> {
    let format =
        OutputFormat::from_path(output).map_err(|e| Failure::Usage(format!("error: {e}")))?;
    let mut roles = vec![Role {
        path: output,
        what: "the output",
        written: true,
    }];
    roles.extend(parts.iter().map(|path| Role {
        path,
        what: "the part",
        written: false,
    }));
    check_paths(&roles).map_err(Failure::Usage)?;
    let mut frame = image::merge(parts, limits).map_err(|e| format!("error: {e}"))?;
    if format != OutputFormat::Exr && frame.aovs().any() {
        if !quiet {
            eprintln!(
                "warning: {} holds colour only: the parts' AOVs are left out (merge to .exr to keep them)",
                output.display()
            );
        }
        frame.normal = None;
        frame.depth = None;
        frame.albedo = None;
    }
    super::sequence::save(&frame, output)?;
    if !quiet {
        eprintln!(
            "merged {} parts into {}x{} -> {}",
            parts.len(),
            frame.width,
            frame.height,
            output.display()
        );
    }
    Ok(())
}
