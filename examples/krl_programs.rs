//! Writes the KRL program of every permitted action that plans and verifies on the shaped
//! example scenes, for the third-party KRL checkers (`.ci/krl-checkers`):
//! `cargo run --release --example krl_programs -- OUT_DIR`. Each program is
//! `OUT_DIR/<scene>_<main>_<action>/p.src` with its `p.dat` (one program per folder, as a cell
//! holds them).

use secc::afford::{Engine, VerdictKind};
use secc::plan::{self, KrlOptions, PlanOptions};
use secc::scene::Scene;
use secc::tables::ONTOLOGY;

const SCENES: [&str; 7] = [
    "scene1_shapes",
    "scene2_shapes",
    "scene3_shapes",
    "two_cubes_shapes",
    "boxed_in_shapes",
    "pour_shapes",
    "kitchen_table",
];

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .ok_or("usage: krl_programs OUT_DIR")?;
    let engine = Engine::new(&ONTOLOGY)?;
    let mut written = 0;
    for name in SCENES {
        let path = format!("{}/examples/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"));
        let scene = Scene::from_path(std::path::Path::new(&path))?;
        for report in engine.afford_all_mains(&scene)? {
            for v in report
                .verdicts
                .iter()
                .filter(|v| v.kind() == VerdictKind::Permitted)
            {
                let Ok(p) = plan::plan(&scene, &ONTOLOGY, v, &PlanOptions::default()) else {
                    continue;
                };
                if !plan::verify(&scene, &ONTOLOGY, v.action(), &p)?.passed() {
                    continue;
                }
                let options = KrlOptions {
                    name: Some("p".to_string()),
                    ..KrlOptions::default()
                };
                let krl = p.to_krl(&options)?;
                let dir = std::path::Path::new(&out).join(format!(
                    "{name}_{}_{}",
                    report.main,
                    v.action().ident
                ));
                std::fs::create_dir_all(&dir)?;
                std::fs::write(dir.join("p.src"), &krl.src)?;
                std::fs::write(dir.join("p.dat"), &krl.dat)?;
                written += 1;
            }
        }
    }
    eprintln!("wrote {written} programs to {out}");
    Ok(())
}
