//! Every error the command line reports goes through [`emit`]: rendered for people
//! (`secc_model::render::human`) or, with `--error-format json` (or a command's own
//! `--format json`), as one JSON object a line on standard error (`secc_model::render::json`).
//!
//! The CLI's own errors are [`CliError`] (one variant a cause, each with its code `cli_...`,
//! help and section of `docs/errors.md`). Every error also says which exit code it calls for
//! ([`Failure::exit`]): decided by its type and variant, never by its code's text.

use super::Exit;
use super::output;
use secc_model::loc::Loc;
use std::sync::atomic::{AtomicBool, Ordering};

/// How errors are printed on standard error (`--error-format`).
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ErrorFormat {
    /// Rendered for people: the code and its docs, the message, the source with the value
    /// underlined, the help.
    #[default]
    Human,
    /// One JSON object a line: `code`, `severity`, `message`, `help`, `docs`, `file`, `line`,
    /// `column`, `path`.
    Json,
}

/// Whether errors are JSON: set once, before the command runs, by [`set_format`].
static JSON: AtomicBool = AtomicBool::new(false);

/// Chooses how every later error is printed.
pub fn set_format(format: ErrorFormat) {
    JSON.store(format == ErrorFormat::Json, Ordering::Relaxed);
}

/// Whether errors are printed as JSON.
pub fn is_json() -> bool {
    JSON.load(Ordering::Relaxed)
}

/// Prints one error on standard error in the chosen format: the one place the CLI renders an
/// error. `at` is its place, when it has one (JSON gives it as fields; people see it drawn from
/// the diagnostic's own source and labels).
pub fn emit(error: &dyn miette::Diagnostic, at: Option<&Loc>) {
    if is_json() {
        output::print_err(&format!("{}\n", secc_model::render::json(error, at)));
    } else {
        output::print_err(&secc_model::render::human_at(error, at, output::style()));
    }
}

/// An error the CLI reports: a diagnostic that knows the exit code it calls for and its place.
pub trait Failure: miette::Diagnostic {
    /// The exit code: 1 for problems in the input, 2 for a wrong use of the command or a file
    /// that could not be read or written.
    fn exit(&self) -> Exit;

    /// Where it is, when it has a place.
    fn at(&self) -> Option<Loc> {
        None
    }
}

/// Reports `error` with [`emit`]; the exit code it calls for.
pub fn fail<E: Failure>(error: &E) -> Exit {
    emit(error, error.at().as_ref());
    error.exit()
}

/// Reports `error`, an error of reading the input `file`, with [`emit`]: its own place, or
/// else that file as a whole; the exit code it calls for.
pub fn fail_in<E: Failure>(error: &E, file: &str) -> Exit {
    let at = error.at().unwrap_or_else(|| Loc::file(file));
    emit(error, Some(&at));
    error.exit()
}

/// Reports every diagnostic of a front-end report, in order; the most serious exit they call
/// for (0 for none, or only warnings).
pub fn fail_all(report: &secc::check::Report) -> Exit {
    report
        .diagnostics
        .iter()
        .map(fail)
        .fold(Exit::Success, worse)
}

/// The more serious of two exits: a usage error over problems in the input over success.
pub fn worse(a: Exit, b: Exit) -> Exit {
    if (a as u8) >= (b as u8) { a } else { b }
}

/// What the command line itself rejects: one variant a cause.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum CliError {
    /// The command line does not parse: an unknown subcommand or option, a missing argument, a
    /// value clap rejects.
    #[error("{message}")]
    #[diagnostic(code(cli_usage), help("{help}"), url("docs/errors.md#cli_usage"))]
    Usage {
        /// What clap says is wrong.
        message: String,
        /// Clap's tip and the command's usage line.
        help: String,
    },
    /// Standard output could not be written (a full disk, `> /dev/full`); a closed pipe is not
    /// this.
    #[error("cannot write to standard output: {error}")]
    #[diagnostic(
        code(cli_write_stdout),
        help("check the disk the output goes to, or write it with `-o FILE`"),
        url("docs/errors.md#cli_write_stdout")
    )]
    WriteStdout {
        /// The system's reason.
        error: String,
    },
    /// Standard input could not be read.
    #[error("cannot read standard input: {error}")]
    #[diagnostic(
        code(cli_read_stdin),
        help("give the text on standard input, or name a file instead of `-`"),
        url("docs/errors.md#cli_read_stdin")
    )]
    ReadStdin {
        /// The system's reason.
        error: String,
    },
    /// An output file (`-o`, `--svg`, `--labels-out`) is one of the command's inputs.
    #[error("`{output}` is an input of this command (`{input}`); it is not overwritten")]
    #[diagnostic(
        code(cli_output_is_input),
        help("write the output to another file"),
        url("docs/errors.md#cli_output_is_input")
    )]
    OutputIsInput {
        /// The output as given.
        output: String,
        /// The input it is, as given.
        input: String,
    },
    /// An output file names a folder.
    #[error("cannot write `{output}`: it is a folder")]
    #[diagnostic(
        code(cli_output_is_folder),
        help("give a file name for the output"),
        url("docs/errors.md#cli_output_is_folder")
    )]
    OutputIsFolder {
        /// The output as given.
        output: String,
    },
    /// An output file could not be written (no such folder, no permission, a full disk,
    /// `ulimit -f`); nothing was replaced.
    #[error("cannot write `{output}`: {error}")]
    #[diagnostic(
        code(cli_write_file),
        help("check the folder exists and is writable, and that the disk has room"),
        url("docs/errors.md#cli_write_file")
    )]
    WriteFile {
        /// The output as given.
        output: String,
        /// The system's reason.
        error: String,
    },
    /// `secc segment` was given something that is not a point cloud.
    #[error("not a point cloud (`.pcd` or `.ply`)")]
    #[diagnostic(
        code(cli_not_a_cloud),
        help("a scene file is segmented already: its objects are listed in it"),
        url("docs/errors.md#cli_not_a_cloud")
    )]
    NotACloud {
        /// The input as given.
        file: String,
    },
    /// `secc segment -o` names a file that is not `.pcd`.
    #[error("`{output}`: the segmented cloud is written as PCD")]
    #[diagnostic(
        code(cli_output_not_pcd),
        help("name the output `….pcd`"),
        url("docs/errors.md#cli_output_not_pcd")
    )]
    OutputNotPcd {
        /// The output as given.
        output: String,
    },
    /// `secc explain` was asked for a code no diagnostic has.
    #[error("no diagnostic has the code `{code}`")]
    #[diagnostic(
        code(cli_unknown_code),
        help("{help}"),
        url("docs/errors.md#cli_unknown_code")
    )]
    UnknownCode {
        /// The code asked for.
        code: String,
        /// The nearest codes.
        help: String,
    },
    /// `--ontology FILE` (or a cases file's `ontology`) has errors; they are reported above.
    #[error("the ontology does not pass `secc check` ({errors} error(s))")]
    #[diagnostic(
        code(cli_ontology_fails_check),
        help(
            "fix the errors above (`secc check {file}` lists them), or drop the option to use the shipped ontology"
        ),
        url("docs/errors.md#cli_ontology_fails_check")
    )]
    OntologyFailsCheck {
        /// The ontology as given.
        file: String,
        /// How many errors it has.
        errors: usize,
    },
    /// `--at` is not a time in a bag (negative, NaN or infinite).
    #[error("`--at {at}` is no time in a bag")]
    #[diagnostic(
        code(cli_bad_time),
        help("give `--at` seconds from the bag's first message, 0 or more"),
        url("docs/errors.md#cli_bad_time")
    )]
    BadTime {
        /// The value given.
        at: f64,
    },
    /// A bag option (`--topic`, `--frame`, `--at`, `--list-topics`) on an input that is not a
    /// bag.
    #[error("{flag} applies to ROS 2 bags (`.mcap`), but this is {what}")]
    #[diagnostic(
        code(cli_bag_option),
        help("drop {flag}, or give a `.mcap` bag"),
        url("docs/errors.md#cli_bag_option")
    )]
    BagOption {
        /// The option given.
        flag: &'static str,
        /// The input as given.
        file: String,
        /// What the input is instead ("a scene file").
        what: &'static str,
    },
    /// A segmentation tolerance without `--segment`.
    #[error("`{flag}` is a segmentation tolerance: it needs `--segment`")]
    #[diagnostic(
        code(cli_needs_segment),
        help("add `--segment` to segment the cloud, or drop `{flag}`"),
        url("docs/errors.md#cli_needs_segment")
    )]
    NeedsSegment {
        /// The option given.
        flag: &'static str,
    },
    /// A point-cloud option (`--labels`, `--label-field`, `--up`, `--segment`, a tolerance)
    /// with a scene file.
    #[error("{flag} applies to point clouds, but this is a scene file")]
    #[diagnostic(
        code(cli_cloud_option),
        help("drop {flag}; a scene file says which way is up with its `up` field"),
        url("docs/errors.md#cli_cloud_option")
    )]
    CloudOption {
        /// The option given.
        flag: &'static str,
        /// The scene file as given.
        file: String,
    },
    /// `secc reason` on a scene file whose objects have no shapes.
    #[error("no shapes, so there are no points to reason about")]
    #[diagnostic(
        code(cli_no_shapes),
        help(
            "give every object a `shape` and a `pose` (docs/scenes.md), or a labelled `.pcd`/`.ply` cloud"
        ),
        url("docs/errors.md#cli_no_shapes")
    )]
    NoShapes {
        /// The scene file as given.
        file: String,
    },
    /// `secc reason --main` or `--other` names an object the input does not have.
    #[error("no object `{id}` (given as `{flag}`)")]
    #[diagnostic(
        code(cli_unknown_object),
        help("{help}"),
        url("docs/errors.md#cli_unknown_object")
    )]
    UnknownObject {
        /// The input as given.
        file: String,
        /// The object named.
        id: String,
        /// The option that named it.
        flag: &'static str,
        /// The nearest objects.
        help: String,
    },
    /// `secc reason --other` names the main object.
    #[error("`{id}` is the main object; --other names the neighbours to reason about")]
    #[diagnostic(
        code(cli_other_is_main),
        help("drop `--other {id}`, or name another object"),
        url("docs/errors.md#cli_other_is_main")
    )]
    OtherIsMain {
        /// The object named twice.
        id: String,
    },
    /// `secc compile --spans` without `--emit json`.
    #[error("--spans applies to `--emit json`")]
    #[diagnostic(
        code(cli_spans_without_json),
        help("drop --spans; the Rust tables always carry their source lines"),
        url("docs/errors.md#cli_spans_without_json")
    )]
    SpansWithoutJson,
    /// `secc graph --all-frames` on an input that is not a bag.
    #[error("`--all-frames` reads every frame of a ROS 2 bag (`.mcap`), but this is not one")]
    #[diagnostic(
        code(cli_all_frames_not_bag),
        help("drop `--all-frames` for a single cloud or scene file"),
        url("docs/errors.md#cli_all_frames_not_bag")
    )]
    AllFramesNotBag {
        /// The input as given.
        file: String,
    },
    /// `secc graph --all-frames` without `--format json`.
    #[error("`--all-frames` writes JSON Lines")]
    #[diagnostic(
        code(cli_all_frames_not_json),
        help("add `--format json` (one scene a line)"),
        url("docs/errors.md#cli_all_frames_not_json")
    )]
    AllFramesNotJson,
    /// `secc plan --base` is not a transform.
    #[error("`--base {text}` is not a transform")]
    #[diagnostic(
        code(cli_bad_base),
        help("give `x,y,z` in metres, or `x,y,z,qw,qx,qy,qz` with a unit quaternion"),
        url("docs/errors.md#cli_bad_base")
    )]
    BadBase {
        /// The value given.
        text: String,
    },
    /// `secc plan --tool-frame` or `--base-frame` is not a KRL frame.
    #[error("`--{option} {text}` is not a frame")]
    #[diagnostic(
        code(cli_bad_frame),
        help(
            "give `null`, a frame number `N` (TOOL_DATA[N] / BASE_DATA[N]), or `x,y,z,a,b,c` in mm and degrees"
        ),
        url("docs/errors.md#cli_bad_frame")
    )]
    BadFrame {
        /// The option (`tool-frame`, `base-frame`).
        option: &'static str,
        /// The value given.
        text: String,
    },
    /// `--action` names no action of the ontology.
    #[error("the ontology has no action `{name}`")]
    #[diagnostic(
        code(cli_unknown_action),
        help("{help}"),
        url("docs/errors.md#cli_unknown_action")
    )]
    UnknownAction {
        /// The name given.
        name: String,
        /// The nearest actions.
        help: String,
    },
    /// `secc plan`: the action is not permitted in this scene (denied or unknown), so there is
    /// nothing to plan. A problem of the input: exit 1.
    #[error("{reason}")]
    #[diagnostic(
        code(cli_not_permitted),
        help("`secc afford SCENE --main ID --explain` gives every action's verdict and reason"),
        url("docs/errors.md#cli_not_permitted")
    )]
    NotPermitted {
        /// The verdict's reason (`cut: denied at layer 2: ...`).
        reason: String,
    },
    /// `secc man` was asked for a subcommand secc does not have.
    #[error("secc has no subcommand `{name}`")]
    #[diagnostic(
        code(cli_unknown_subcommand),
        help("{help}"),
        url("docs/errors.md#cli_unknown_subcommand")
    )]
    UnknownSubcommand {
        /// The name given.
        name: String,
        /// The nearest subcommands.
        help: String,
    },
    /// The manual page could not be rendered (clap_mangen failed).
    #[error("cannot render the manual page: {error}")]
    #[diagnostic(
        code(cli_man_page),
        help("report it: the page is generated from secc's own option definitions"),
        url("docs/errors.md#cli_man_page")
    )]
    ManPage {
        /// The renderer's reason.
        error: String,
    },
    /// `secc fmt --check`: a file is not in the canonical layout. A problem of the input: exit 1.
    #[error("not formatted")]
    #[diagnostic(
        code(cli_not_formatted),
        help("run `secc fmt` on it to rewrite it in the canonical layout"),
        url("docs/errors.md#cli_not_formatted")
    )]
    NotFormatted {
        /// The file as given (`<stdin>` for standard input).
        file: String,
    },
}

impl CliError {
    /// The exit code of each cause.
    pub fn exit(&self) -> Exit {
        match self {
            CliError::NotPermitted { .. } | CliError::NotFormatted { .. } => Exit::Failure,
            CliError::Usage { .. }
            | CliError::WriteStdout { .. }
            | CliError::ReadStdin { .. }
            | CliError::OutputIsInput { .. }
            | CliError::OutputIsFolder { .. }
            | CliError::WriteFile { .. }
            | CliError::NotACloud { .. }
            | CliError::OutputNotPcd { .. }
            | CliError::UnknownCode { .. }
            | CliError::OntologyFailsCheck { .. }
            | CliError::BadTime { .. }
            | CliError::BagOption { .. }
            | CliError::NeedsSegment { .. }
            | CliError::CloudOption { .. }
            | CliError::NoShapes { .. }
            | CliError::UnknownObject { .. }
            | CliError::OtherIsMain { .. }
            | CliError::SpansWithoutJson
            | CliError::AllFramesNotBag { .. }
            | CliError::AllFramesNotJson
            | CliError::BadBase { .. }
            | CliError::BadFrame { .. }
            | CliError::UnknownAction { .. }
            | CliError::UnknownSubcommand { .. }
            | CliError::ManPage { .. } => Exit::Usage,
        }
    }

    /// A clap error as a usage error: its first line is the message, the rest (a tip, the
    /// usage line) the help.
    pub fn usage(error: &clap::Error) -> CliError {
        let text = error.render().to_string();
        let mut lines = text.lines().map(str::trim_end);
        let first = lines.next().unwrap_or_default();
        let message = first.strip_prefix("error: ").unwrap_or(first).to_owned();
        let help: Vec<&str> = lines
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .map(|l| l.strip_prefix("tip: ").unwrap_or(l))
            .collect();
        CliError::Usage {
            message,
            help: help.join("\n"),
        }
    }
}

impl Failure for CliError {
    fn exit(&self) -> Exit {
        CliError::exit(self)
    }

    /// The input the error is about, when it is about one (an output is no place in an input).
    fn at(&self) -> Option<Loc> {
        match self {
            CliError::NotACloud { file }
            | CliError::OntologyFailsCheck { file, .. }
            | CliError::BagOption { file, .. }
            | CliError::CloudOption { file, .. }
            | CliError::NoShapes { file }
            | CliError::UnknownObject { file, .. }
            | CliError::AllFramesNotBag { file }
            | CliError::NotFormatted { file } => Some(Loc::file(file.clone())),
            _ => None,
        }
    }
}

/// The front end's diagnostics: an unreadable file is exit 2, any other error of the ontology
/// exit 1, a warning 0; the place is the diagnostic's line and column.
impl Failure for secc::check::Diagnostic {
    fn exit(&self) -> Exit {
        if self.is_unreadable() {
            Exit::Usage
        } else if self.is_warning() {
            Exit::Success
        } else {
            Exit::Failure
        }
    }

    fn at(&self) -> Option<Loc> {
        let (line, column) = self.line_column();
        Some(Loc::line_column(self.file.name.to_string(), line, column))
    }
}

/// Reading an input (a scene, a cloud, a bag, a label or cases file) and segmenting it fail
/// with a `Located` error: exit 2, the input cannot be used; the place is the error's own.
impl<K: miette::Diagnostic + Send + Sync + 'static> Failure for secc_model::loc::Located<K> {
    fn exit(&self) -> Exit {
        Exit::Usage
    }

    fn at(&self) -> Option<Loc> {
        Some(self.at.clone())
    }
}

/// A query the scene or ontology cannot answer (an unknown object, attribute or tool): exit 2.
impl Failure for secc::afford::AffordError {
    fn exit(&self) -> Exit {
        Exit::Usage
    }

    fn at(&self) -> Option<Loc> {
        secc::afford::AffordError::at(self).cloned()
    }
}

impl Failure for secc::geometry::GeometryError {
    fn exit(&self) -> Exit {
        Exit::Usage
    }
}

/// Planning: 2 for what was given wrongly, 1 for an action that cannot be planned here.
impl Failure for secc::plan::PlanError {
    fn exit(&self) -> Exit {
        if self.is_invalid_input() {
            Exit::Usage
        } else {
            Exit::Failure
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use secc_model::loc::Located;

    /// A stage's kind.
    #[derive(Debug, thiserror::Error, miette::Diagnostic)]
    #[error("kind")]
    #[diagnostic()]
    struct Kind;

    #[test]
    fn a_located_error_has_its_place_and_exits_2() {
        let located = Located::new(Kind, Loc::line_column("s.json", 2, 9));
        assert_eq!(
            Failure::at(&located),
            Some(Loc::line_column("s.json", 2, 9))
        );
        assert_eq!(Failure::exit(&located), Exit::Usage);
    }

    #[test]
    fn exit_codes_follow_the_variant() {
        assert_eq!(
            CliError::NotFormatted {
                file: "a.sec".into()
            }
            .exit(),
            Exit::Failure
        );
        assert_eq!(CliError::SpansWithoutJson.exit(), Exit::Usage);
    }
}
