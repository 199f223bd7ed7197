//! secc's primitive script: one primitive a line, numbers printed so that they read back
//! exactly (see the grammar in `docs/execution.md`).

use std::fmt::Write as _;

use super::PlanError;
use super::model::{Bound, Plan, Pose, Step};
use secc_model::ontology::Transform;

/// The format's version, the script's first line (`lwr 1`).
pub const LWR_VERSION: &str = "1";

fn pose_text(pose: &Pose) -> String {
    let [x, y, z] = pose.pos;
    let [w, i, j, k] = pose.quat;
    // `{}` prints the shortest text that parses back to the same f64.
    format!("pos {x} {y} {z} quat {w} {i} {j} {k}")
}

impl Plan {
    /// The plan as an lwr script.
    pub fn to_lwr(&self) -> String {
        let mut out = String::new();
        out.push_str("# secc primitive script: one primitive a line, poses of the TCP in the robot base frame\n");
        out.push_str("# (metres, quaternions w x y z); see docs/execution.md\n");
        let _ = writeln!(out, "lwr {LWR_VERSION}");
        let _ = writeln!(out, "secc {}", self.secc);
        let _ = writeln!(out, "action {}", self.action);
        for b in &self.binding {
            let _ = writeln!(out, "bind {} {}", b.role, b.object);
        }
        let _ = writeln!(out, "base {}", pose_text(&self.base));
        let [hx, hy, hz] = self.hand;
        let _ = writeln!(out, "hand box {hx} {hy} {hz}");
        for step in &self.steps {
            match step {
                Step::Move {
                    role,
                    transform,
                    poses,
                } => {
                    let poses: Vec<String> = poses.iter().map(pose_text).collect();
                    let _ = writeln!(out, "move {role} {transform} {}", poses.join(" "));
                }
                Step::Home { poses } => {
                    let poses: Vec<String> = poses.iter().map(pose_text).collect();
                    let _ = writeln!(out, "home {}", poses.join(" "));
                }
                Step::Grasp { role } => {
                    let _ = writeln!(out, "grasp {role}");
                }
                Step::Release { role } => {
                    let _ = writeln!(out, "release {role}");
                }
            }
        }
        out
    }

    /// Reads an lwr script back into a plan; errors give line:column.
    pub fn from_lwr(text: &str) -> Result<Plan, PlanError> {
        let mut header = Header::default();
        let mut steps = Vec::new();
        let mut first_step_line = None;
        for (n, raw) in text.lines().enumerate() {
            let line_no = n + 1;
            let content = raw.split('#').next().unwrap_or("");
            let mut tokens = Tokens::new(content, line_no);
            let Some(keyword) = tokens.next() else {
                continue;
            };
            if header.lwr.is_none() {
                if keyword.text != "lwr" {
                    return Err(keyword.expected("the first line `lwr 1`"));
                }
                let version = tokens.word("the format version `1`")?;
                if version.text != LWR_VERSION {
                    return Err(version.expected("the format version `1`"));
                }
                tokens.end()?;
                header.lwr = Some(());
                continue;
            }
            let primitive = matches!(keyword.text, "move" | "home" | "grasp" | "release");
            if !primitive && first_step_line.is_some() {
                return Err(keyword.expected("a primitive (`move`, `home`, `grasp` or `release`)"));
            }
            match keyword.text {
                "secc" => {
                    let v = tokens.word("the secc version")?;
                    set_once(&keyword, &mut header.secc, v.text.to_string())?;
                }
                "action" => {
                    let v = tokens.word("the action identifier")?;
                    set_once(&keyword, &mut header.action, v.text.to_string())?;
                }
                "bind" => {
                    let role = tokens.word("a role (`main`, `support(primary)`)")?;
                    let object = tokens.word("an object id")?;
                    if header.binding.iter().any(|b| b.role == role.text) {
                        return Err(role.expected("a role not bound yet"));
                    }
                    header.binding.push(Bound {
                        role: role.text.to_string(),
                        object: object.text.to_string(),
                    });
                }
                "base" => {
                    let pose = tokens.pose()?;
                    set_once(&keyword, &mut header.base, pose)?;
                }
                "hand" => {
                    tokens.keyword("box")?;
                    let hand = [
                        tokens.length("the hand box's half extent x")?,
                        tokens.length("the hand box's half extent y")?,
                        tokens.length("the hand box's half extent z")?,
                    ];
                    set_once(&keyword, &mut header.hand, hand)?;
                }
                "move" | "home" | "grasp" | "release" => {
                    first_step_line.get_or_insert(line_no);
                    steps.push(step(&keyword, &mut tokens, &header.binding)?);
                }
                _ => {
                    return Err(keyword.expected(
                        "`secc`, `action`, `bind`, `base`, `hand` or a primitive (`move`, `home`, `grasp`, `release`)",
                    ));
                }
            }
            tokens.end()?;
        }
        let at = first_step_line.unwrap_or(text.lines().count() + 1);
        let missing = |field| PlanError::LwrMissingHeader { line: at, field };
        if header.lwr.is_none() {
            return Err(missing("lwr"));
        }
        Ok(Plan {
            secc: header.secc.ok_or_else(|| missing("secc"))?,
            action: header.action.ok_or_else(|| missing("action"))?,
            binding: header.binding,
            base: header.base.ok_or_else(|| missing("base"))?,
            hand: header.hand.ok_or_else(|| missing("hand"))?,
            steps,
        })
    }
}

#[derive(Default)]
struct Header {
    lwr: Option<()>,
    secc: Option<String>,
    action: Option<String>,
    binding: Vec<Bound>,
    base: Option<Pose>,
    hand: Option<[f64; 3]>,
}

/// Sets a header field; giving it a second time is an error.
fn set_once<T>(keyword: &Token, slot: &mut Option<T>, value: T) -> Result<(), PlanError> {
    if slot.is_some() {
        return Err(keyword.expected(&format!("one `{}` line only", keyword.text)));
    }
    *slot = Some(value);
    Ok(())
}

fn step(keyword: &Token, tokens: &mut Tokens, binding: &[Bound]) -> Result<Step, PlanError> {
    let role = |tokens: &mut Tokens| -> Result<String, PlanError> {
        let r = tokens.word("a role")?;
        if binding.iter().all(|b| b.role != r.text) {
            return Err(PlanError::LwrUnbound {
                line: r.line,
                column: r.column,
                role: r.text.to_string(),
            });
        }
        Ok(r.text.to_string())
    };
    Ok(match keyword.text {
        "move" => {
            let role = role(tokens)?;
            let t = tokens.word("a transform")?;
            let transform = Transform::from_keyword(t.text).ok_or_else(|| {
                let names: Vec<&str> = Transform::ALL.iter().map(|t| t.keyword()).collect();
                t.expected(&format!("a transform ({})", names.join(", ")))
            })?;
            Step::Move {
                role,
                transform,
                poses: tokens.poses()?,
            }
        }
        "home" => Step::Home {
            poses: tokens.poses()?,
        },
        "grasp" => Step::Grasp {
            role: role(tokens)?,
        },
        _ => Step::Release {
            role: role(tokens)?,
        },
    })
}

/// A word of a line and where it starts.
struct Token<'t> {
    text: &'t str,
    line: usize,
    column: usize,
}

impl Token<'_> {
    fn expected(&self, what: &str) -> PlanError {
        PlanError::LwrSyntax {
            line: self.line,
            column: self.column,
            expected: what.to_string(),
            found: self.text.to_string(),
        }
    }
}

/// The words of one line.
struct Tokens<'t> {
    words: std::iter::Peekable<std::vec::IntoIter<Token<'t>>>,
    line: usize,
    end_column: usize,
}

impl<'t> Tokens<'t> {
    fn new(content: &'t str, line: usize) -> Tokens<'t> {
        let mut words = Vec::new();
        let mut start = None;
        let mut column = 0;
        for (i, (byte, c)) in content.char_indices().enumerate() {
            column = i + 1;
            match (c.is_whitespace(), start) {
                (false, None) => start = Some((byte, column)),
                (true, Some((b, col))) => {
                    words.push(Token {
                        text: &content[b..byte],
                        line,
                        column: col,
                    });
                    start = None;
                }
                _ => {}
            }
        }
        if let Some((b, col)) = start {
            words.push(Token {
                text: &content[b..],
                line,
                column: col,
            });
        }
        Tokens {
            words: words.into_iter().peekable(),
            line,
            end_column: column + 1,
        }
    }

    fn next(&mut self) -> Option<Token<'t>> {
        self.words.next()
    }

    fn peek(&mut self) -> Option<&Token<'t>> {
        self.words.peek()
    }

    fn missing(&self, what: &str) -> PlanError {
        PlanError::LwrSyntax {
            line: self.line,
            column: self.end_column,
            expected: what.to_string(),
            found: String::new(),
        }
    }

    fn word(&mut self, what: &str) -> Result<Token<'t>, PlanError> {
        self.next().ok_or_else(|| self.missing(what))
    }

    fn keyword(&mut self, word: &str) -> Result<Token<'t>, PlanError> {
        let what = format!("`{word}`");
        let t = self.word(&what)?;
        if t.text != word {
            return Err(t.expected(&what));
        }
        Ok(t)
    }

    fn number(&mut self, what: &str) -> Result<f64, PlanError> {
        let t = self.word(what)?;
        match t.text.parse::<f64>() {
            Ok(v) if v.is_finite() && !t.text.contains(['e', 'E', 'i', 'n', 'N']) => Ok(v),
            _ => Err(t.expected(&format!("{what} (a decimal number)"))),
        }
    }

    /// A number > 0.
    fn length(&mut self, what: &str) -> Result<f64, PlanError> {
        let end = self.end_column;
        let column = self.peek().map_or(end, |t| t.column);
        let v = self.number(what)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(PlanError::LwrSyntax {
                line: self.line,
                column,
                expected: format!("{what} (a length > 0)"),
                found: v.to_string(),
            })
        }
    }

    fn pose(&mut self) -> Result<Pose, PlanError> {
        self.keyword("pos")?;
        let pos = [self.number("x")?, self.number("y")?, self.number("z")?];
        let quat_token = self.keyword("quat")?;
        let quat = [
            self.number("quaternion w")?,
            self.number("quaternion x")?,
            self.number("quaternion y")?,
            self.number("quaternion z")?,
        ];
        let norm = quat.iter().map(|v| v * v).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > 1e-6 {
            return Err(PlanError::LwrQuaternion {
                line: quat_token.line,
                column: quat_token.column,
                norm,
            });
        }
        Ok(Pose { pos, quat })
    }

    /// One pose or more, to the end of the line.
    fn poses(&mut self) -> Result<Vec<Pose>, PlanError> {
        let mut poses = vec![self.pose()?];
        while self.peek().is_some() {
            poses.push(self.pose()?);
        }
        Ok(poses)
    }

    fn end(&mut self) -> Result<(), PlanError> {
        match self.next() {
            Some(t) => Err(t.expected("the end of the line")),
            None => Ok(()),
        }
    }
}
