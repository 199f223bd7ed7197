//! `secc fmt [--check] FILE...`: put ontology files in the canonical layout
//! (`docs/language.md`, "Formatting").

use super::Exit;
use super::error::{CliError, fail, fail_all, worse};
use super::output;
use secc::check::Report;
use std::path::{Path, PathBuf};

/// Arguments of `secc fmt`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Ontology files, each rewritten in place when its layout changes; `-` formats standard
    /// input to standard output. Includes are not followed.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Write nothing: report each file that is not formatted, with the first lines that would
    /// change, and exit 1 if there is one.
    #[arg(long)]
    pub check: bool,
}

/// How many changed lines of each side `--check` shows.
const SHOWN: usize = 6;
/// Unchanged lines shown before the change.
const CONTEXT: usize = 2;

/// Runs `secc fmt`.
pub fn run(args: &Args) -> Exit {
    let mut exit = Exit::Success;
    let mut changed = 0;
    for path in &args.files {
        let result = if path.as_os_str() == "-" {
            standard_input(args.check)
        } else {
            file(path, args.check)
        };
        match result {
            Ok(true) => changed += 1,
            Ok(false) => {}
            Err(e) => exit = worse(exit, e),
        }
    }
    if args.check && changed > 0 {
        exit = worse(exit, Exit::Failure);
        // Each file's error said how to fix it; this is the count.
        if !super::error::is_json() {
            errln!("{changed} of {} file(s) not formatted", args.files.len());
        }
    } else if changed > 0 {
        errln!("formatted {changed} of {} file(s)", args.files.len());
    }
    exit
}

/// Formats one file; `Ok(true)` when its layout is not (with `--check`) or was not the
/// canonical one.
fn file(path: &Path, check: bool) -> Result<bool, Exit> {
    let formatted = secc::format_path(path).map_err(report)?;
    if formatted.is_formatted() {
        return Ok(false);
    }
    let name = path.display().to_string();
    if check {
        not_formatted(&name, &formatted.original, &formatted.formatted);
        return Ok(true);
    }
    // The file is both this command's input and its output: nothing else to protect.
    output::write_files(&[(path, formatted.formatted.as_bytes())], &[])?;
    Ok(true)
}

/// Formats standard input to standard output (with `--check`, only reports).
fn standard_input(check: bool) -> Result<bool, Exit> {
    let name = "<stdin>";
    let text =
        secc::limits::read_text(Path::new("/dev/stdin"), secc::limits::ONTOLOGY).map_err(|e| {
            fail(&CliError::ReadStdin {
                error: e.to_string(),
            })
        })?;
    let formatted = secc::format_str(&text, name).map_err(report)?;
    if check {
        let differs = formatted != text;
        if differs {
            not_formatted(name, &text, &formatted);
        }
        return Ok(differs);
    }
    match output::print(&formatted) {
        Exit::Success => Ok(false),
        e => Err(e),
    }
}

/// Prints a report's diagnostics; the exit it calls for.
fn report(report: Report) -> Exit {
    fail_all(&report)
}

/// Reports a file that is not formatted, with (for people) the first lines that would change.
fn not_formatted(name: &str, original: &str, formatted: &str) {
    fail(&CliError::NotFormatted {
        file: name.to_owned(),
    });
    if !super::error::is_json() {
        output::print_err(&first_difference(name, original, formatted));
    }
}

/// A short unified diff of the first lines that differ: a few unchanged lines before, then at
/// most [`SHOWN`] lines of each side (the whole file is one change, its common start and end
/// aside, which is enough to see what the formatter wants).
fn first_difference(name: &str, old: &str, new: &str) -> String {
    let old: Vec<&str> = old.lines().collect();
    let new: Vec<&str> = new.lines().collect();
    let prefix = old.iter().zip(&new).take_while(|(a, b)| a == b).count();
    let suffix = old[prefix..]
        .iter()
        .rev()
        .zip(new[prefix..].iter().rev())
        .take_while(|(a, b)| a == b)
        .count();
    let removed = &old[prefix..old.len() - suffix];
    let added = &new[prefix..new.len() - suffix];
    let start = prefix.saturating_sub(CONTEXT);
    let context = &old[start..prefix];
    let mut text = format!(
        "--- {name}\n+++ {name} (formatted)\n@@ -{},{} +{},{} @@\n",
        start + 1,
        context.len() + removed.len(),
        start + 1,
        context.len() + added.len()
    );
    for line in context {
        text.push_str(&format!(" {line}\n"));
    }
    for (sign, lines) in [('-', removed), ('+', added)] {
        for line in lines.iter().take(SHOWN) {
            text.push_str(&format!("{sign}{line}\n"));
        }
        if lines.len() > SHOWN {
            text.push_str(&format!("{sign}... {} more line(s)\n", lines.len() - SHOWN));
        }
    }
    if removed.is_empty() && added.is_empty() {
        text.push_str("  (only the newlines at the end of the file differ)\n");
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_diff_shows_the_first_change_with_context() {
        let diff = first_difference("f.sec", "a\nb\nc\nx  y\nd\n", "a\nb\nc\nx y\nd\n");
        assert_eq!(
            diff,
            "--- f.sec\n+++ f.sec (formatted)\n@@ -2,3 +2,3 @@\n b\n c\n-x  y\n+x y\n"
        );
    }

    #[test]
    fn the_diff_names_a_change_of_final_newlines() {
        let diff = first_difference("f.sec", "a", "a\n");
        assert!(diff.contains("only the newlines"), "{diff}");
    }
}
