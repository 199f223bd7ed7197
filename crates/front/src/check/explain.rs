//! `docs/errors.md`, built into secc: the explanation of each diagnostic code, for
//! `secc explain CODE` (an installed binary has no docs folder beside it).

/// The whole page.
const ERRORS_MD: &str = include_str!("../../../../docs/errors.md");

/// The section of `docs/errors.md` that explains `code` (from its `## `code`` heading to the
/// next section, part heading (`# Runtime errors`) or marker comment), or `None` for a code
/// that has none.
pub fn explain(code: &str) -> Option<&'static str> {
    let heading = format!("## `{code}`\n");
    let start = ERRORS_MD.find(&heading)?;
    let body = &ERRORS_MD[start..];
    let mut end = heading.len();
    for line in body[heading.len()..].split_inclusive('\n') {
        if line.starts_with("## ") || line.starts_with("# ") || line.starts_with("<!--") {
            break;
        }
        end += line.len();
    }
    Some(body[..end].trim_end())
}

/// Every code `docs/errors.md` explains, in its order.
pub fn codes() -> Vec<&'static str> {
    ERRORS_MD
        .lines()
        .filter_map(|line| line.strip_prefix("## `")?.strip_suffix('`'))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_section_runs_to_the_next_heading() {
        let text = explain("bad_cell").expect("bad_cell is documented");
        assert!(text.starts_with("## `bad_cell`\n"), "{text}");
        assert!(!text[3..].contains("\n## "), "{text}");
        // The last section before a part heading stops before it.
        let codes = codes();
        for code in &codes {
            let text = explain(code).expect("listed");
            assert!(
                !text.contains("\n# ") && !text.contains("<!--"),
                "{code}: {text}"
            );
        }
        assert!(explain("no_such_code").is_none());
        assert!(codes.contains(&"unused_role"));
        // The last section ends at the end of the page.
        let last = codes.last().copied().expect("codes");
        assert!(explain(last).is_some_and(|t| !t.is_empty()));
    }
}
