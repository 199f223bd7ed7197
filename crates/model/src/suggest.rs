//! "Did you mean": the one rule every stage uses to name the likely intended word (an action,
//! a role, a scene object, a field, a topic, a code) when the given one is unknown.

/// The candidate closest to `word`, if close enough to be a likely typo: at most one edit per
/// three letters (at least one), where an edit is an insertion, a deletion, a substitution or a
/// swap of two neighbouring letters (`mian` -> `main`), letters compared without case. A
/// candidate equal to `word` is not a suggestion. Ties go to the candidate first in byte order,
/// so the answer does not depend on the candidates' order.
pub fn closest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (word.chars().count() / 3).max(1);
    let lower = word.to_lowercase();
    candidates
        .into_iter()
        .filter(|c| *c != word)
        .map(|c| (strsim::osa_distance(&lower, &c.to_lowercase()), c))
        .filter(|&(d, _)| d <= limit)
        .min()
        .map(|(_, c)| c)
}

/// The help for an unknown `word`: ``did you mean `x`?`` when one candidate is close, else the
/// list of them (``the actions are: `push`, `cut` ``), or `there are no actions`. `what` is the
/// candidates' kind in the plural (`objects`, `actions`, `codes`, ...).
pub fn did_you_mean(word: &str, candidates: &[&str], what: &str) -> String {
    help_or(word, candidates.iter().copied(), || {
        if candidates.is_empty() {
            format!("there are no {what}")
        } else {
            format!("the {what} are: {}", quoted_list(candidates))
        }
    })
}

/// The help for an unknown `word`: ``did you mean `x`?`` when a candidate is close, else
/// `otherwise()` (what to do instead: where the names are declared, what they are).
pub fn help_or<'a>(
    word: &str,
    candidates: impl IntoIterator<Item = &'a str>,
    otherwise: impl FnOnce() -> String,
) -> String {
    match closest(word, candidates) {
        Some(near) => format!("did you mean `{near}`?"),
        None => otherwise(),
    }
}

/// `` `a`, `b`, `c` ``: names as they appear in messages.
pub fn quoted_list(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    quoted.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_the_nearest_name() {
        let names = ["main", "primary", "secondary"];
        assert_eq!(closest("secondry", names), Some("secondary"));
        assert_eq!(closest("mian", names), Some("main"));
        assert_eq!(closest("MAIN", names), Some("main"));
        assert_eq!(closest("table", names), None);
        assert_eq!(
            closest("main", names),
            None,
            "the word itself is no suggestion"
        );
    }

    #[test]
    fn ties_do_not_depend_on_order() {
        assert_eq!(closest("cap", ["cup", "cat"]), Some("cat"));
        assert_eq!(closest("cap", ["cat", "cup"]), Some("cat"));
    }

    #[test]
    fn help_names_the_near_word_or_lists_them() {
        let actions = ["push", "cut"];
        assert_eq!(
            did_you_mean("psuh", &actions, "actions"),
            "did you mean `push`?"
        );
        assert_eq!(
            did_you_mean("stir", &actions, "actions"),
            "the actions are: `push`, `cut`"
        );
        assert_eq!(did_you_mean("stir", &[], "actions"), "there are no actions");
    }
}
