//! KUKA KRL: a `.src` program and its `.dat` with one `E6POS` per pose.
//!
//! Positions in mm, orientations as A B C in degrees with R = Rz(A)·Ry(B)·Rx(C) (KUKA's
//! convention). PTP to the first pose, LIN for the rest; the gripper is `$OUT[n]`.

use nalgebra::{Rotation3, UnitQuaternion, Vector3};

use super::PlanError;
use super::model::{Plan, Step};

/// How the KRL program is written.
#[derive(Clone, Debug, PartialEq)]
pub struct KrlOptions {
    /// The program's name (`DEF name( )`, the file stem); default `secc_` + the action.
    pub name: Option<String>,
    /// Cartesian path speed `$VEL.CP`, m/s (default 0.1).
    pub speed: f64,
    /// The gripper's outputs.
    pub gripper: Gripper,
}

impl Default for KrlOptions {
    fn default() -> Self {
        KrlOptions {
            name: None,
            speed: 0.1,
            gripper: Gripper::default(),
        }
    }
}

/// Which digital outputs drive the gripper. With one output (`close == open`, the default
/// `$OUT[1]`), TRUE closes and FALSE opens; with two, the one named is set TRUE and the other
/// FALSE.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Gripper {
    /// The output that closes the gripper.
    pub close: u16,
    /// The output that opens it.
    pub open: u16,
    /// Wait after switching, milliseconds (default 500).
    pub wait_ms: u32,
}

impl Default for Gripper {
    fn default() -> Self {
        Gripper {
            close: 1,
            open: 1,
            wait_ms: 500,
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

fn valid_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && name.len() <= 24
}

impl Plan {
    /// The plan as a KRL `.src` and `.dat` pair.
    pub fn to_krl(&self, options: &KrlOptions) -> Result<Krl, PlanError> {
        let name = match &options.name {
            Some(n) => n.clone(),
            None => {
                let mut n = format!("secc_{}", self.action);
                n.truncate(24);
                n
            }
        };
        if !valid_name(&name) {
            return Err(PlanError::BadOption {
                option: "krl name",
                value: format!("`{name}`"),
                expected: "a KRL name: a letter or `_`, then letters, digits or `_`, at most 24",
            });
        }
        if !(options.speed.is_finite() && options.speed > 0.0 && options.speed <= 3.0) {
            return Err(PlanError::BadOption {
                option: "speed",
                value: options.speed.to_string(),
                expected: "a path speed in (0, 3] m/s",
            });
        }
        let g = options.gripper;
        for (option, value) in [("close output", g.close), ("open output", g.open)] {
            if !(1..=4096).contains(&value) {
                return Err(PlanError::BadOption {
                    option,
                    value: value.to_string(),
                    expected: "an output number in 1..=4096",
                });
            }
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
        let mut dat = String::new();
        src.push_str(&format!("DEF {name}( )\n"));
        src.push_str(&header);
        src.push_str(&format!("$VEL.CP = {}\n", num(options.speed, 4)));
        dat.push_str(&format!("DEFDAT {name} PUBLIC\n"));
        dat.push_str(&header);
        let mut n = 0;
        for step in &self.steps {
            src.push_str(&format!("; {}\n", step.describe()));
            match step {
                Step::Grasp { .. } => gripper_lines(&mut src, g, true),
                Step::Release { .. } => gripper_lines(&mut src, g, false),
                Step::Move { .. } | Step::Home { .. } => {
                    for pose in step.poses() {
                        n += 1;
                        let motion = if n == 1 { "PTP" } else { "LIN" };
                        src.push_str(&format!("{motion} P{n}\n"));
                        let [a, b, c] = abc(&pose.to_isometry().rotation);
                        let mm = |v: f64| num(v * 1000.0, 3);
                        dat.push_str(&format!(
                            "DECL E6POS P{n} = {{X {}, Y {}, Z {}, A {}, B {}, C {}}}\n",
                            mm(pose.pos[0]),
                            mm(pose.pos[1]),
                            mm(pose.pos[2]),
                            num(a, 6),
                            num(b, 6),
                            num(c, 6)
                        ));
                    }
                }
            }
        }
        src.push_str("END\n");
        dat.push_str("ENDDAT\n");
        Ok(Krl { name, src, dat })
    }
}

fn gripper_lines(src: &mut String, g: Gripper, close: bool) {
    if g.close == g.open {
        let value = if close { "TRUE" } else { "FALSE" };
        src.push_str(&format!("$OUT[{}] = {value}\n", g.close));
    } else {
        let (on, off) = if close {
            (g.close, g.open)
        } else {
            (g.open, g.close)
        };
        src.push_str(&format!("$OUT[{off}] = FALSE\n"));
        src.push_str(&format!("$OUT[{on}] = TRUE\n"));
    }
    if g.wait_ms > 0 {
        src.push_str(&format!(
            "WAIT SEC {}\n",
            num(f64::from(g.wait_ms) / 1000.0, 3)
        ));
    }
}
