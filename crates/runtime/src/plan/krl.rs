//! KUKA KRL: a `.src` program and its `.dat` with one `E6POS` per pose, written for a KSS cell.
//!
//! The program starts and ends with `PTP XHOME` (the HOME the cell declares in `$config.dat`),
//! goes point-to-point to the plan's start pose with the arm configuration fixed (S, T, E1 for
//! the 7-axis LWR), then moves in straight lines (LIN) through the plan, blending (`C_DIS`) only
//! past via poses in free space. Positions are in mm, orientations A B C in degrees with
//! R = Rz(A)·Ry(B)·Rx(C) (KUKA's convention). The gripper is switched on `$OUT[n]` after an
//! advance-run stop, so that it fires at the point and not while the arm is still moving there.
//! What is assumed about the cell is in `docs/execution.md`, "KRL on a cell".

use nalgebra::{Rotation3, UnitQuaternion, Vector3};

use super::PlanError;
use super::model::{Plan, Pose, Step};
use secc_model::ontology::Transform;

/// How the KRL program is written.
#[derive(Clone, Debug, PartialEq)]
pub struct KrlOptions {
    /// The program's name (`DEF name( )`, the file stem); default `secc_` + the action.
    pub name: Option<String>,
    /// Cartesian path speed `$VEL.CP`, m/s (default 0.1; 0.001 to 2).
    pub speed: f64,
    /// Speed and acceleration of point-to-point motions, percent of the axes' maxima
    /// (`$VEL_AXIS`, `$ACC_AXIS`, `$VEL_EXTAX[1]`, `$ACC_EXTAX[1]`; default 20).
    pub axis_percent: u8,
    /// The tool frame (`$TOOL`; default `TOOL_DATA[1]`).
    pub tool: CellFrame,
    /// The base frame the poses are relative to (`$BASE`; default `$NULLFRAME`, the robot's
    /// base when `$ROBROOT` is the world).
    pub base: CellFrame,
    /// Status S of the first PTP target (default 2).
    pub status: u8,
    /// Turn T of the first PTP target (default 2).
    pub turn: u8,
    /// The LWR's redundancy angle E1 (degrees, default 0), kept on every pose.
    pub e1: f64,
    /// Blending distance `$APO.CDIS` past via poses, mm (default 10; 0 stops at every pose). It
    /// must stay below the plan's clearance (5 cm by default).
    pub blend_mm: f64,
    /// The gripper's outputs and confirmations.
    pub gripper: Gripper,
}

impl Default for KrlOptions {
    fn default() -> Self {
        KrlOptions {
            name: None,
            speed: 0.1,
            axis_percent: 20,
            tool: CellFrame::Data(1),
            base: CellFrame::Null,
            status: 2,
            turn: 2,
            e1: 0.0,
            blend_mm: 10.0,
            gripper: Gripper::default(),
        }
    }
}

/// A frame of the cell: `$NULLFRAME`, one of the controller's numbered frames (`TOOL_DATA[n]`,
/// `BASE_DATA[n]`), or given here.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CellFrame {
    /// `$NULLFRAME` (no offset).
    Null,
    /// `TOOL_DATA[n]` or `BASE_DATA[n]`, set with `BAS(#TOOL, n)` or `BAS(#BASE, n)`.
    Data(u8),
    /// `X Y Z` (mm) and `A B C` (degrees).
    Explicit([f64; 6]),
}

/// Which digital outputs drive the gripper, and which inputs confirm it. With one output
/// (`close == open`, the default `$OUT[1]`), TRUE closes and FALSE opens; with two, the one
/// named is set TRUE and the other FALSE.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Gripper {
    /// The output that closes the gripper.
    pub close: u16,
    /// The output that opens it.
    pub open: u16,
    /// Wait after switching, milliseconds (default 500; at most 60 000).
    pub wait_ms: u32,
    /// An input that is TRUE once the gripper has closed (`WAIT FOR $IN[n]`); none by default.
    pub closed_input: Option<u16>,
    /// An input that is TRUE once the gripper has opened.
    pub opened_input: Option<u16>,
}

impl Default for Gripper {
    fn default() -> Self {
        Gripper {
            close: 1,
            open: 1,
            wait_ms: 500,
            closed_input: None,
            opened_input: None,
        }
    }
}

/// A KRL program: the `.src` and the `.dat` text, and the name both files take.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Krl {
    /// The program name (write `name.src` and `name.dat`).
    pub name: String,
    /// The `.src` text.
    pub src: String,
    /// The `.dat` text.
    pub dat: String,
}

/// KUKA's A B C (degrees, to 1e-6) of a rotation: R = Rz(A)·Ry(B)·Rx(C), B in [−90, 90], A and C
/// in (−180, 180]. At gimbal lock
/// (|B| = 90°) only A − C (B = 90) or A + C (B = −90) is defined: secc sets C = 0.
pub fn abc(rotation: &UnitQuaternion<f64>) -> [f64; 3] {
    let m = rotation.to_rotation_matrix();
    let r = m.matrix();
    let sb = (-r[(2, 0)]).clamp(-1.0, 1.0);
    let (a, b, c) = if sb.abs() > 1.0 - 1e-12 {
        (
            (-r[(0, 1)]).atan2(r[(1, 1)]),
            sb.signum() * std::f64::consts::FRAC_PI_2,
            0.0,
        )
    } else {
        (
            r[(1, 0)].atan2(r[(0, 0)]),
            sb.atan2(r[(0, 0)].hypot(r[(1, 0)])),
            r[(2, 1)].atan2(r[(2, 2)]),
        )
    };
    [a, b, c].map(|x| {
        // Rounded as printed (6 decimals), so that -180 and 180, the same angle, print as 180.
        let d = (x.to_degrees() * 1e6).round() / 1e6;
        if d <= -180.0 { 180.0 } else { d + 0.0 }
    })
}

/// The rotation of KUKA's A B C (degrees).
pub fn from_abc(a: f64, b: f64, c: f64) -> UnitQuaternion<f64> {
    let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), a.to_radians());
    let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), b.to_radians());
    let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), c.to_radians());
    UnitQuaternion::from_rotation_matrix(&(rz * ry * rx))
}

/// Formats a number with `decimals` places, without trailing zeros and never as `-0`.
fn num(x: f64, decimals: usize) -> String {
    let s = format!("{:.*}", decimals, x);
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" { "0".to_string() } else { s }
}

/// KRL's reserved words (the ANTLR KRL grammar's keywords and KSS's motion and spline words);
/// KRL is case-insensitive, so none of them can name a program.
const KEYWORDS: &[&str] = &[
    "AND",
    "ANIN",
    "ANOUT",
    "BOOL",
    "BRAKE",
    "B_AND",
    "B_EXOR",
    "B_NOT",
    "B_OR",
    "CASE",
    "CAST_FROM",
    "CAST_TO",
    "CHAR",
    "CIRC",
    "CIRC_REL",
    "CONST",
    "CONTINUE",
    "C_DIS",
    "C_ORI",
    "C_PTP",
    "C_VEL",
    "DECL",
    "DEF",
    "DEFAULT",
    "DEFDAT",
    "DEFFCT",
    "DELAY",
    "DISTANCE",
    "DO",
    "ELSE",
    "END",
    "ENDDAT",
    "ENDFCT",
    "ENDFOR",
    "ENDIF",
    "ENDLOOP",
    "ENDSPLINE",
    "ENDSWITCH",
    "ENDWHILE",
    "ENUM",
    "EXIT",
    "EXOR",
    "EXT",
    "EXTFCT",
    "FALSE",
    "FOR",
    "GLOBAL",
    "GOTO",
    "HALT",
    "IF",
    "IMPORT",
    "IN",
    "INT",
    "INTERRUPT",
    "IS",
    "LIN",
    "LIN_REL",
    "LOOP",
    "MAXIMUM",
    "MINIMUM",
    "NOT",
    "OFF",
    "ON",
    "OR",
    "OUT",
    "PRIO",
    "PTP",
    "PTP_REL",
    "PUBLIC",
    "REAL",
    "REPEAT",
    "RESUME",
    "RETURN",
    "SCIRC",
    "SEC",
    "SIGNAL",
    "SLIN",
    "SPL",
    "SPLINE",
    "SPTP",
    "STEP",
    "STRUC",
    "SWITCH",
    "THEN",
    "TO",
    "TRIGGER",
    "TRUE",
    "UNTIL",
    "WAIT",
    "WHEN",
    "WHILE",
];

/// Why `name` cannot name a KRL program, if it cannot.
fn name_problem(name: &str) -> Option<&'static str> {
    let mut chars = name.chars();
    let shape = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !shape || name.len() > 24 {
        Some("a KRL name: a letter or `_`, then letters, digits or `_`, at most 24")
    } else if KEYWORDS.iter().any(|k| k.eq_ignore_ascii_case(name)) {
        Some("a name that is not a KRL keyword (give another with `--name`)")
    } else {
        None
    }
}

/// How far from the base (m) a pose may lie: more than any KUKA arm reaches, so that only a
/// mistaken `--base` is refused.
const REACH_LIMIT: f64 = 10.0;

/// Orientation speed (°/s) and accelerations (m/s², °/s²) of the LIN motions: KUKA's defaults
/// halved, for a program run for the first time.
const ORI_SPEED: f64 = 100.0;
const CP_ACC: f64 = 1.0;
const ORI_ACC: f64 = 100.0;

fn bad(option: &'static str, value: String, expected: &'static str) -> PlanError {
    PlanError::BadOption {
        option,
        value,
        expected,
    }
}

impl KrlOptions {
    /// Checks every option, naming the first that is out of range.
    pub fn validate(&self) -> Result<(), PlanError> {
        if !(self.speed.is_finite() && (0.001..=2.0).contains(&self.speed)) {
            return Err(bad(
                "speed",
                self.speed.to_string(),
                "a path speed from 0.001 to 2 m/s",
            ));
        }
        if !(1..=100).contains(&self.axis_percent) {
            return Err(bad(
                "axis speed",
                self.axis_percent.to_string(),
                "a percentage from 1 to 100",
            ));
        }
        for (option, frame, max) in [("tool", self.tool, 16), ("base", self.base, 32)] {
            match frame {
                CellFrame::Null => {}
                CellFrame::Data(n) if (1..=max).contains(&n) => {}
                CellFrame::Data(n) => {
                    return Err(bad(
                        option,
                        n.to_string(),
                        "a frame number from 1 to 16 (tool) or 32 (base)",
                    ));
                }
                CellFrame::Explicit(f) => {
                    let ok = f[..3].iter().all(|x| x.is_finite() && x.abs() <= 10_000.0)
                        && f[3..].iter().all(|x| x.is_finite() && x.abs() <= 180.0);
                    if !ok {
                        return Err(bad(
                            option,
                            format!("{f:?}"),
                            "X Y Z within 10 000 mm and A B C within 180°",
                        ));
                    }
                }
            }
        }
        if self.status > 7 {
            return Err(bad("status", self.status.to_string(), "S from 0 to 7"));
        }
        if self.turn > 63 {
            return Err(bad("turn", self.turn.to_string(), "T from 0 to 63"));
        }
        if !(self.e1.is_finite() && self.e1.abs() <= 170.0) {
            return Err(bad("e1", self.e1.to_string(), "the LWR's E1 within ±170°"));
        }
        if !(self.blend_mm.is_finite() && (0.0..=50.0).contains(&self.blend_mm)) {
            return Err(bad(
                "blend",
                self.blend_mm.to_string(),
                "a blending distance from 0 to 50 mm",
            ));
        }
        let g = self.gripper;
        let ports = [
            ("close output", Some(g.close)),
            ("open output", Some(g.open)),
            ("closed input", g.closed_input),
            ("opened input", g.opened_input),
        ];
        for (option, value) in ports {
            if let Some(v) = value.filter(|v| !(1..=4096).contains(v)) {
                return Err(bad(option, v.to_string(), "a port number from 1 to 4096"));
            }
        }
        if g.wait_ms > 60_000 {
            return Err(bad(
                "gripper wait",
                g.wait_ms.to_string(),
                "at most 60 000 ms",
            ));
        }
        Ok(())
    }
}

/// A `.src` line, indented by fold depth.
fn line(src: &mut String, depth: usize, text: &str) {
    for _ in 0..depth {
        src.push_str("  ");
    }
    src.push_str(text);
    src.push('\n');
}

fn frame_text(f: &[f64; 6]) -> String {
    format!(
        "{{X {}, Y {}, Z {}, A {}, B {}, C {}}}",
        num(f[0], 3),
        num(f[1], 3),
        num(f[2], 3),
        num(f[3], 6),
        num(f[4], 6),
        num(f[5], 6)
    )
}

/// The tool, base, speeds and blending, set after `BAS(#INITMOV, 0)` (which resets them).
fn set_up(src: &mut String, o: &KrlOptions) {
    line(
        src,
        1,
        ";FOLD SECC INI: tool, base, speeds, accelerations, blending",
    );
    match o.tool {
        CellFrame::Null => line(src, 2, "$TOOL = $NULLFRAME"),
        CellFrame::Data(n) => line(src, 2, &format!("BAS(#TOOL, {n})")),
        CellFrame::Explicit(f) => line(src, 2, &format!("$TOOL = {}", frame_text(&f))),
    }
    match o.base {
        CellFrame::Null => line(src, 2, "$BASE = $NULLFRAME"),
        CellFrame::Data(n) => line(src, 2, &format!("BAS(#BASE, {n})")),
        CellFrame::Explicit(f) => line(src, 2, &format!("$BASE = {}", frame_text(&f))),
    }
    let p = o.axis_percent;
    for axis in 1..=6 {
        line(src, 2, &format!("$VEL_AXIS[{axis}] = {p}"));
    }
    for axis in 1..=6 {
        line(src, 2, &format!("$ACC_AXIS[{axis}] = {p}"));
    }
    line(src, 2, &format!("$VEL_EXTAX[1] = {p}"));
    line(src, 2, &format!("$ACC_EXTAX[1] = {p}"));
    line(src, 2, &format!("$VEL.CP = {}", num(o.speed, 4)));
    line(src, 2, &format!("$VEL.ORI1 = {}", num(ORI_SPEED, 1)));
    line(src, 2, &format!("$VEL.ORI2 = {}", num(ORI_SPEED, 1)));
    line(src, 2, &format!("$ACC.CP = {}", num(CP_ACC, 2)));
    line(src, 2, &format!("$ACC.ORI1 = {}", num(ORI_ACC, 1)));
    line(src, 2, &format!("$ACC.ORI2 = {}", num(ORI_ACC, 1)));
    line(src, 2, &format!("$APO.CDIS = {}", num(o.blend_mm, 1)));
    line(src, 1, ";ENDFOLD (SECC INI)");
}

/// Switches the gripper at the point the arm has reached: `WAIT SEC 0` stops the advance run
/// (which would otherwise set the output while the previous motion is still running), then the
/// output, the dwell, and the confirmation if there is an input for it.
fn gripper_lines(src: &mut String, g: Gripper, close: bool) {
    line(src, 0, "WAIT SEC 0");
    if g.close == g.open {
        let value = if close { "TRUE" } else { "FALSE" };
        line(src, 0, &format!("$OUT[{}] = {value}", g.close));
    } else {
        let (on, off) = if close {
            (g.close, g.open)
        } else {
            (g.open, g.close)
        };
        line(src, 0, &format!("$OUT[{off}] = FALSE"));
        line(src, 0, &format!("$OUT[{on}] = TRUE"));
    }
    if g.wait_ms > 0 {
        let seconds = num(f64::from(g.wait_ms) / 1000.0, 3);
        line(src, 0, &format!("WAIT SEC {seconds}"));
    }
    let confirm = if close {
        g.closed_input
    } else {
        g.opened_input
    };
    if let Some(input) = confirm {
        line(src, 0, &format!("WAIT FOR $IN[{input}]"));
    }
}

/// The `.dat` declarations, one `E6POS` a pose.
struct Points<'a> {
    options: &'a KrlOptions,
    dat: String,
    count: usize,
}

impl Points<'_> {
    /// Declares the next point and returns its name; `ptp` targets carry S and T.
    fn declare(&mut self, pose: &Pose, ptp: bool) -> Result<String, PlanError> {
        self.count += 1;
        let name = format!("P{}", self.count);
        // `hypot`, not `norm`: 1e300 squared would print as `inf`.
        let distance = pose.pos.iter().fold(0.0_f64, |d, &c| d.hypot(c));
        if distance.is_nan() || distance > REACH_LIMIT {
            return Err(bad(
                "pose",
                format!("{name} at {distance:.3e} m from the robot base"),
                "poses within 10 m of the base (check `--base`)",
            ));
        }
        let [a, b, c] = abc(&pose.to_isometry().rotation);
        let mm = |v: f64| num(v * 1000.0, 3);
        let status = if ptp {
            format!(", S {}, T {}", self.options.status, self.options.turn)
        } else {
            String::new()
        };
        self.dat.push_str(&format!(
            "DECL E6POS {name} = {{X {}, Y {}, Z {}, A {}, B {}, C {}{status}, E1 {}, E2 0, E3 0, \
             E4 0, E5 0, E6 0}}\n",
            mm(pose.pos[0]),
            mm(pose.pos[1]),
            mm(pose.pos[2]),
            num(a, 6),
            num(b, 6),
            num(c, 6),
            num(self.options.e1, 3),
        ));
        Ok(name)
    }
}

impl Plan {
    /// The plan as a KRL `.src` and `.dat` pair for a KSS cell (see the module's notes).
    pub fn to_krl(&self, options: &KrlOptions) -> Result<Krl, PlanError> {
        options.validate()?;
        let name = match &options.name {
            Some(n) => n.clone(),
            None => {
                let mut n = format!("secc_{}", self.action);
                n.truncate(24);
                n
            }
        };
        if let Some(expected) = name_problem(&name) {
            return Err(bad("krl name", format!("`{name}`"), expected));
        }
        let binding: Vec<String> = self
            .binding
            .iter()
            .map(|b| format!("{} = {}", b.role, b.object))
            .collect();
        let header = format!(
            "; secc {}: {} ({})\n",
            self.secc,
            self.action,
            binding.join(", ")
        );
        let mut src = String::new();
        src.push_str("&ACCESS RVP\n&REL 1\n");
        src.push_str(&format!("DEF {name}( )\n"));
        src.push_str(&header);
        src.push_str(
            "; Assumptions about the cell: secc's docs/execution.md, \"KRL on a cell\".\n",
        );
        line(&mut src, 0, ";FOLD INI");
        line(&mut src, 1, ";FOLD BASISTECH INI");
        line(
            &mut src,
            2,
            "GLOBAL INTERRUPT DECL 3 WHEN $STOPMESS == TRUE DO IR_STOPM( )",
        );
        line(&mut src, 2, "INTERRUPT ON 3");
        line(&mut src, 2, "BAS(#INITMOV, 0)");
        line(&mut src, 1, ";ENDFOLD (BASISTECH INI)");
        set_up(&mut src, options);
        line(&mut src, 0, ";ENDFOLD (INI)");

        let mut points = Points {
            options,
            dat: String::new(),
            count: 0,
        };
        line(&mut src, 0, "; HOME, from $config.dat");
        line(&mut src, 0, "PTP XHOME");
        if let Some(start) = self.start() {
            let p = points.declare(start, true)?;
            line(
                &mut src,
                0,
                "; the plan's start: its home pose, arm configuration fixed",
            );
            line(&mut src, 0, &format!("PTP {p}"));
        }
        let blend = options.blend_mm > 0.0;
        let mut holding = false;
        for step in &self.steps {
            line(&mut src, 0, &format!("; {}", step.describe()));
            match step {
                Step::Grasp { .. } => {
                    gripper_lines(&mut src, options.gripper, true);
                    holding = true;
                }
                Step::Release { .. } => {
                    gripper_lines(&mut src, options.gripper, false);
                    holding = false;
                }
                Step::Move { .. } | Step::Home { .. } => {
                    let approach = matches!(
                        step,
                        Step::Move {
                            transform: Transform::Approach,
                            ..
                        }
                    );
                    if approach && !holding {
                        // Open before every approach: the hand must arrive open.
                        gripper_lines(&mut src, options.gripper, false);
                    }
                    for (pose, via) in step.poses().iter().zip(step.via()) {
                        let p = points.declare(pose, false)?;
                        let suffix = if via && blend { " C_DIS" } else { "" };
                        line(&mut src, 0, &format!("LIN {p}{suffix}"));
                    }
                }
            }
        }
        line(&mut src, 0, "; back to HOME");
        line(&mut src, 0, "PTP XHOME");
        src.push_str("END\n");

        let mut dat = String::new();
        dat.push_str("&ACCESS RVP\n&REL 1\n");
        dat.push_str(&format!("DEFDAT {name}\n"));
        dat.push_str(&header);
        dat.push_str(&points.dat);
        dat.push_str("ENDDAT\n");
        Ok(Krl { name, src, dat })
    }
}
