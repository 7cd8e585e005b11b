//! `pilc report DIR`: a run folder's report written again from its files.

use std::path::Path;

use crate::{interrupt, Failure};

/// Writes the report of the run folder `dir` and says what it wrote.
pub fn cmd_report(dir: &Path) -> Result<(), Failure> {
    interrupt::stop_at_once();
    // A stop at once leaves the old figures or the new ones, never the scratch folders.
    let scratch = pilc_report::scratch_paths(dir);
    interrupt::guard(&scratch);
    let files = pilc_report::write_report(dir)?;
    interrupt::release(&scratch);
    crate::out::say(&format!(
        "wrote {} and {} figure files in {:.2} s",
        files.html.display(),
        files.images.len(),
        files.seconds
    ));
    Ok(())
}
