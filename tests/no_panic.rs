//! No input makes a reader panic: every line-prefix of `ontology.sec` and a few thousand seeded
//! byte mutations of it give a clean result or diagnostics; seeded mutations of shipped scene
//! files, label files and clouds (PCD in all three layouts, PLY ascii and binary) give a
//! result or an error, and the scenes built from the clouds that still read build or fail
//! cleanly. The seeds are fixed, so CI runs the same bounded budget every time.

fn compile(text: &str) {
    // Every outcome is fine except a panic, which fails the test by itself; the report must
    // also render, since that is what users see.
    if let Err(report) = secc::compile_str(text, "mutant.sec") {
        assert!(
            !report.diagnostics.is_empty(),
            "an error without a diagnostic"
        );
        let _ = secc::check::render::human(
            &report,
            secc::check::render::Style {
                color: false,
                width: 80,
            },
        );
    }
}

#[path = "support/rng.rs"]
mod rng;
use rng::mutate;

fn source() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/ontology.sec"))
        .expect("ontology.sec")
}

#[test]
fn every_line_prefix() {
    let text = source();
    let mut end = 0;
    for line in text.split_inclusive('\n') {
        end += line.len();
        compile(&text[..end]);
        // Cut inside the line too, where most half-typed tokens are.
        let mid = end - line.len() / 2;
        if text.is_char_boundary(mid) {
            compile(&text[..mid]);
        }
    }
}

#[test]
fn seeded_byte_mutations() {
    let text = source().into_bytes();
    let alphabet = b"TNA{}()/,:=!*\"\n #xX_";
    mutate(&text, alphabet, 0x5EC_C0DE, 3000, |bytes| {
        compile(&String::from_utf8_lossy(bytes));
    });
}

fn example(path: &str) -> Vec<u8> {
    std::fs::read(format!("{}/{path}", env!("CARGO_MANIFEST_DIR"))).expect("a shipped example")
}

#[test]
fn mutated_scene_files_give_a_scene_or_an_error() {
    let alphabet = b"{}[]\":,.-0123456789eE \ntruefalsnul\\";
    for (i, path) in [
        "examples/scenes/kitchen_table.json",
        "examples/scenes/scene1_shapes.json",
    ]
    .into_iter()
    .enumerate()
    {
        mutate(&example(path), alphabet, 0x5CE + i as u64, 1500, |bytes| {
            let text = String::from_utf8_lossy(bytes);
            if let Ok(scene) = secc::scene::Scene::from_json_str(&text, "mutant.json") {
                // What a valid mutant leads to must not panic either.
                let _ = scene.to_scene_json();
            }
        });
    }
}

#[test]
fn mutated_label_files_give_names_or_an_error() {
    let alphabet = b"{}\":,0123456789 \n\\u";
    mutate(
        &example("examples/clouds/scene2.labels.json"),
        alphabet,
        0x1AB,
        1500,
        |bytes| {
            let _ = secc::cloud::LabelNames::from_json_str(&String::from_utf8_lossy(bytes), "m");
        },
    );
}

#[test]
fn mutated_clouds_give_a_cloud_or_an_error() {
    use secc::cloud::{LabelNames, PcdData, read_pcd, read_ply, write_pcd, write_ply};
    use secc::scene::{CloudOptions, Scene};
    let shaped = Scene::from_json_str(
        &String::from_utf8_lossy(&example("examples/scenes/two_cubes_shapes.json")),
        "two_cubes.json",
    )
    .expect("the example");
    let cloud = shaped.sample_cloud(0.02, 1).expect("a spacing");
    let options = CloudOptions::default();
    let from = |c: &secc::cloud::LabelledCloud| {
        let _ = Scene::from_cloud(c, &LabelNames::default(), &options);
    };
    // Every layout: header bytes and data bytes are both mutated.
    let alphabet = b"0123456789 .-\nFIELDSxyzlabePOINTSWIDTH\x00\xFF";
    for (i, data) in [PcdData::Ascii, PcdData::Binary, PcdData::BinaryCompressed]
        .into_iter()
        .enumerate()
    {
        mutate(
            &write_pcd(&cloud, data),
            alphabet,
            0xC0 + i as u64,
            400,
            |bytes| {
                if let Ok(c) = read_pcd(bytes, "m.pcd", None) {
                    from(&c);
                }
            },
        );
    }
    for (i, format) in [
        secc::cloud::PlyFormat::Ascii,
        secc::cloud::PlyFormat::BinaryLittleEndian,
    ]
    .into_iter()
    .enumerate()
    {
        mutate(
            &write_ply(&cloud, format),
            alphabet,
            0x91 + i as u64,
            400,
            |bytes| {
                if let Ok(c) = read_ply(bytes, "m.ply", None) {
                    from(&c);
                }
            },
        );
    }
}
