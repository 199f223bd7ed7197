//! The reports of several queries side by side, like the paper's Table 2: one column per query,
//! one row per action, ✓ permitted, - denied, n unknown.

use super::AffordReport;

/// Renders reports as an aligned text table (plain text, no colour, no trailing spaces). Rows
/// are the actions of the first report, in ontology order; every report must come from the same
/// ontology (they do when one [`super::Engine`] made them).
pub fn table(reports: &[AffordReport<'_>]) -> String {
    let Some(first) = reports.first() else {
        return String::new();
    };
    let mut rows: Vec<(String, Vec<String>)> = vec![
        (
            "scene".into(),
            reports.iter().map(|r| r.scene.to_string()).collect(),
        ),
        (
            "main".into(),
            reports.iter().map(|r| r.main.to_string()).collect(),
        ),
        (
            "primary".into(),
            reports
                .iter()
                .map(|r| r.primary.unwrap_or("").to_string())
                .collect(),
        ),
        (
            "secondary".into(),
            reports
                .iter()
                .map(|r| r.secondary.unwrap_or("").to_string())
                .collect(),
        ),
    ];
    for (i, verdict) in first.verdicts.iter().enumerate() {
        let cells = reports
            .iter()
            .map(|r| {
                r.verdicts
                    .get(i)
                    .map_or(String::new(), |v| v.symbol().to_string())
            })
            .collect();
        rows.push((verdict.action().name.to_string(), cells));
    }
    let width = |s: &str| s.chars().count();
    let label_width = rows
        .iter()
        .map(|(label, _)| width(label))
        .max()
        .unwrap_or(0);
    let column_widths: Vec<usize> = (0..reports.len())
        .map(|c| {
            rows.iter()
                .map(|(_, cells)| width(&cells[c]))
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut out = String::new();
    for (label, cells) in &rows {
        let mut line = pad(label, label_width);
        for (cell, &w) in cells.iter().zip(&column_widths) {
            line.push_str("  ");
            line.push_str(&pad(cell, w));
        }
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

fn pad(text: &str, width: usize) -> String {
    let mut s = text.to_string();
    s.extend(std::iter::repeat_n(
        ' ',
        width.saturating_sub(text.chars().count()),
    ));
    s
}
