//! The Markdown table the bench prints: one row per figure, its cells formatted alike.

/// The table's head: what, pilc, anchor, ratio, target.
pub const HEAD: &str = "| what | pilc | anchor | ratio | target |\n|---|---|---|---|---|\n";

/// A row: what, pilc, anchor, ratio, target.
pub fn row(out: &mut String, cells: [&str; 5]) {
    out.push_str(&format!("| {} |\n", cells.join(" | ")));
}

/// Seconds as milliseconds with three decimals.
pub fn ms(s: f64) -> String {
    format!("{:.3} ms", s * 1e3)
}

/// Bytes as whole megabytes.
pub fn mb(b: u64) -> String {
    format!("{:.0} MB", b as f64 / 1e6)
}
