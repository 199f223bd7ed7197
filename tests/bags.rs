//! ROS 2 bags: `sensor_msgs/msg/PointCloud2` in rosbag2 MCAP, read from bags an independent
//! writer made (`tests/data/bags/make_bags.py`, rosbags 0.11.9) and from messages serialised
//! here by hand for the cases no writer makes on purpose (lies, cuts, other encodings).

// A `BagError` (a cause at a place) is over clippy's 128 bytes; tests return it as it is.
#![allow(clippy::result_large_err)]

use std::path::PathBuf;
use std::process::{Command, Output};
use std::time::Instant;

use nalgebra::Point3;
use secc::cloud::bag::{Bag, BagError, BagErrorKind, Frame, MessageAt};
use secc::cloud::cdr::{decode_point_cloud2, to_cloud};
use secc::cloud::{LabelledCloud, ReadOptions};

#[path = "support/rng.rs"]
mod rng;
use rng::mutate;

fn data(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(path)
}

fn bag(name: &str) -> Bag {
    Bag::open(&data(&format!("bags/{name}"))).unwrap_or_else(|e| panic!("{e}"))
}

const RAW: ReadOptions = ReadOptions {
    label_field: None,
    require_labels: false,
};

fn secc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_secc"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("secc runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `secc ARGS` that must exit 0; its stdout.
fn ok(args: &[&str]) -> String {
    let o = secc(args);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
    stdout(&o)
}

/// `secc ARGS` that must exit 2; its stderr.
fn usage(args: &[&str]) -> String {
    let o = secc(args);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stdout(&o));
    stderr(&o)
}

/// The 40 points every `/variants/*` topic holds (make_bags.py's `variant_points`).
fn variant_points() -> Vec<[f64; 3]> {
    (0..40)
        .map(|i| {
            let i = f64::from(i);
            [0.01 * i, 0.5 - 0.02 * i, 1.0 + 0.001 * i * i]
        })
        .collect()
}

fn f32_points() -> Vec<Point3<f64>> {
    variant_points()
        .iter()
        .map(|p| p.map(|c| f64::from(c as f32)).into())
        .collect()
}

fn variant(name: &str, options: &ReadOptions) -> LabelledCloud {
    bag("synthetic.mcap")
        .read(
            Some(&format!("/variants/{name}")),
            Frame::default(),
            options,
        )
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .cloud
}

#[test]
fn every_layout_rosbags_writes_decodes_to_the_same_points() {
    let labels: Vec<u32> = (0..40).map(|i| i % 3 + 1).collect();
    let colors: Vec<[u8; 3]> = (0..40u32)
        .map(|i| {
            [
                (i * 7 % 256) as u8,
                (i * 13 % 256) as u8,
                (i * 29 % 256) as u8,
            ]
        })
        .collect();
    let le = variant("le", &ReadOptions::default());
    assert_eq!(le.points, f32_points());
    assert_eq!(le.labels, labels);
    assert!(le.labelled && le.colors.is_none() && le.image_size.is_none());
    // Big-endian CDR around big-endian point data: the same cloud, bit for bit.
    assert_eq!(variant("be", &ReadOptions::default()), le);
    // Row padding (row_step > width × point_step) and gaps in point_step change nothing.
    let padded = variant("padded", &ReadOptions::default());
    assert_eq!((&padded.points, &padded.labels), (&le.points, &le.labels));
    assert_eq!(padded.image_size, Some((8, 5)));
    // Organized, is_dense false: the NaN points are dropped and counted, the rest in order.
    let organized = variant("organized", &ReadOptions::default());
    assert_eq!(
        (&organized.points, &organized.labels),
        (&le.points, &le.labels)
    );
    assert_eq!(
        (organized.skipped_non_finite, organized.image_size),
        (8, Some((8, 6)))
    );
    // FLOAT64 keeps the doubles rosbags was given.
    let f64s = variant("f64", &ReadOptions::default());
    for (got, want) in f64s.points.iter().zip(variant_points()) {
        assert!(
            (got - Point3::from(want)).norm() < 1e-12,
            "{got} vs {want:?}"
        );
    }
    assert_eq!(f64s.labels, labels);
    // Colours: packed in a float (`rgb`) or a uint32 (`rgba`) give the same bytes.
    for name in ["rgb", "rgba"] {
        let c = variant(name, &ReadOptions::default());
        assert_eq!(c.colors.as_ref(), Some(&colors), "{name}");
        assert_eq!(c.points, le.points, "{name}");
    }
    // No label field: read raw (every label 0, not labelled), refused when labels are needed.
    let raw = variant("nolabel", &RAW);
    assert_eq!(raw.points, le.points);
    assert!(!raw.labelled && raw.labels.iter().all(|&l| l == 0));
    let err = bag("synthetic.mcap")
        .read(
            Some("/variants/nolabel"),
            Frame::default(),
            &ReadOptions::default(),
        )
        .expect_err("labels required");
    assert!(
        matches!(err.kind, BagErrorKind::NoLabelField { .. }),
        "{err}"
    );
    assert_eq!(
        err.one_line(),
        format!(
            "{} (at #0 on /variants/nolabel): the points have no `label` field \
             (their fields: x, y, z)",
            data("bags/synthetic.mcap").display()
        )
    );
}

#[test]
fn the_mug_frame_is_the_mug_pcd() {
    let pcd = secc::cloud::read_path(&data("real/mug.pcd"), None).expect("mug.pcd");
    let started = Instant::now();
    let frame = bag("mug.mcap")
        .read(None, Frame::default(), &ReadOptions::default())
        .expect("the mug frame");
    eprintln!("mug.mcap opened and decoded in {:?}", started.elapsed());
    assert_eq!(frame.cloud.points, pcd.points);
    assert_eq!(frame.cloud.labels, pcd.labels);
    assert_eq!(frame.frame_id, "camera_depth_optical_frame");
    assert_eq!((frame.stamp, frame.seconds), ((1_700_000_000, 0), 0.0));
    // The whole pipeline: the same scene, byte for byte.
    let labels = "tests/data/real/mug.labels.json";
    let from_pcd = ok(&[
        "graph",
        "tests/data/real/mug.pcd",
        "--labels",
        labels,
        "--format",
        "json",
    ]);
    let from_bag = ok(&[
        "graph",
        "tests/data/bags/mug.mcap",
        "--labels",
        labels,
        "--format",
        "json",
    ]);
    assert_eq!(from_bag, from_pcd);
    assert!(from_bag.contains("\"mug\""), "{from_bag}");
}

#[test]
fn list_topics_shows_every_topic_with_its_type_and_count() {
    let out = ok(&["graph", "tests/data/bags/synthetic.mcap", "--list-topics"]);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 1 + 9, "{out}");
    assert!(
        lines[0].starts_with("topic") && lines[0].ends_with("messages"),
        "{out}"
    );
    assert!(
        lines.iter().any(|l| l.starts_with("/scene/points ")
            && l.contains("sensor_msgs/msg/PointCloud2")
            && l.ends_with(" 3")),
        "{out}"
    );
    let mug = ok(&[
        "afford",
        "tests/data/bags/mug.mcap",
        "--list-topics",
        "--main",
        "x",
    ]);
    assert!(
        mug.contains("/chatter") && mug.contains("std_msgs/msg/String"),
        "{mug}"
    );
}

fn scene_json(extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "graph",
        "tests/data/bags/synthetic.mcap",
        "--topic",
        "/scene/points",
    ];
    args.extend(extra);
    // With hulls as shapes, so where the box is shows.
    args.extend(["--format", "json", "--shapes"]);
    serde_json::from_str(&ok(&args)).expect("JSON")
}

#[test]
fn frame_and_at_choose_the_message() {
    let frames: Vec<serde_json::Value> = (0..3)
        .map(|i| scene_json(&["--frame", &i.to_string()]))
        .collect();
    assert_eq!(scene_json(&[]), frames[0], "the default is the first frame");
    assert_ne!(frames[0], frames[1], "the box moved");
    // Frames are 0.5 s apart: `--at` takes the first at or after the time.
    assert_eq!(scene_json(&["--at", "0.3"]), frames[1]);
    assert_eq!(scene_json(&["--at", "0.5"]), frames[1]);
    assert_eq!(scene_json(&["--at", "1"]), frames[2]);
    let o = secc(&[
        "graph",
        "tests/data/bags/synthetic.mcap",
        "--topic",
        "/scene/points",
        "--frame",
        "2",
    ]);
    let note = "topic `/scene/points`, message 2 of 3, logged at 1.000 s, frame_id `table`";
    assert!(stderr(&o).contains(note), "{}", stderr(&o));
    // The synthetic box stands on the table.
    let on = "\"label_2\" -- \"label_1\" [dir=forward, style=bold]";
    assert!(stdout(&o).contains(on), "{}", stdout(&o));
}

#[test]
fn all_frames_streams_one_scene_a_line() {
    let o = secc(&[
        "graph",
        "tests/data/bags/synthetic.mcap",
        "--topic",
        "/scene/points",
        "--all-frames",
        "--format",
        "json",
        "--shapes",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // Not a terminal: no progress bar on stderr.
    assert!(!stderr(&o).contains('\r'), "{}", stderr(&o));
    let out = stdout(&o);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 3, "{out}");
    assert!(
        lines[0] != lines[1] && lines[1] != lines[2],
        "the box moves"
    );
    for (i, line) in lines.iter().enumerate() {
        let parsed: serde_json::Value = serde_json::from_str(line).expect("a JSON line");
        assert_eq!(
            parsed,
            scene_json(&["--frame", &i.to_string()]),
            "frame {i}"
        );
    }
    // The same document, compacted: the text without the whitespace between tokens.
    let first = ok(&[
        "graph",
        "tests/data/bags/synthetic.mcap",
        "--topic",
        "/scene/points",
        "--format",
        "json",
        "--shapes",
    ]);
    assert_eq!(lines[0], first.split_whitespace().collect::<String>());
}

#[test]
fn afford_segments_a_bag_frame_end_to_end() {
    let out = ok(&[
        "afford",
        "tests/data/bags/mug.mcap",
        "--topic",
        "/camera/depth/points",
        "--segment",
        "--main",
        "object_1",
    ]);
    assert!(out.contains("object_1"), "{out}");
    // The only PointCloud2 topic is the default (`/chatter` is another type).
    assert_eq!(
        ok(&[
            "afford",
            "tests/data/bags/mug.mcap",
            "--segment",
            "--main",
            "object_1"
        ]),
        out
    );
}

#[test]
fn bag_options_are_refused_on_other_inputs() {
    let err = usage(&["graph", "examples/scenes/scene2.json", "--topic", "/p"]);
    assert!(err.contains("--topic applies to ROS 2 bags"), "{err}");
    let err = usage(&["graph", "tests/data/real/mug.pcd", "--frame", "1"]);
    assert!(err.contains("--frame applies to ROS 2 bags"), "{err}");
    let err = usage(&[
        "graph",
        "tests/data/real/mug.pcd",
        "--all-frames",
        "--format",
        "json",
    ]);
    assert!(
        err.contains("`--all-frames` reads every frame of a ROS 2 bag"),
        "{err}"
    );
    let err = usage(&["graph", "tests/data/bags/mug.mcap", "--all-frames"]);
    assert!(err.contains("`--all-frames` writes JSON Lines"), "{err}");
    let err = usage(&["graph", "tests/data/bags/mug.mcap", "--at=-1"]);
    assert!(err.contains("`--at -1` is no time in a bag"), "{err}");
}

#[test]
fn topic_and_frame_errors_say_what_there_is() {
    let synthetic = bag("synthetic.mcap");
    let read = |bag: &Bag, topic: Option<&str>, frame| {
        bag.read(topic, frame, &ReadOptions::default())
            .expect_err("an error")
    };
    let err = read(&synthetic, Some("/scene/pionts"), Frame::default());
    assert!(
        matches!(err.kind, BagErrorKind::NoSuchTopic { .. }),
        "{err}"
    );
    assert!(
        format!("{err:?}").contains("did you mean `/scene/points`?"),
        "{err:?}"
    );
    let err = read(&synthetic, Some("/elsewhere/entirely"), Frame::default());
    assert!(
        format!("{err:?}").contains("the PointCloud2 topics are: `/scene/points`"),
        "{err:?}"
    );
    let err = read(&synthetic, None, Frame::default());
    assert!(matches!(err.kind, BagErrorKind::WhichTopic { .. }), "{err}");
    assert!(
        err.to_string().contains("`/scene/points`, `/variants/be`"),
        "{err}"
    );
    let err = read(&bag("mug.mcap"), Some("/chatter"), Frame::default());
    assert!(
        matches!(err.kind, BagErrorKind::NotPointCloud2 { .. }),
        "{err}"
    );
    assert!(
        err.to_string()
            .contains("carries std_msgs/msg/String (cdr)"),
        "{err}"
    );
    let err = read(&synthetic, Some("/scene/points"), Frame::Index(3));
    assert!(
        err.to_string()
            .ends_with("has 3 message(s), so there is no frame 3"),
        "{err}"
    );
    let err = read(&synthetic, Some("/scene/points"), Frame::At(1.5));
    assert!(
        matches!(err.kind, BagErrorKind::AtPastEnd { last, .. } if last == 1.0),
        "{err}"
    );
    let err = usage(&[
        "graph",
        "tests/data/bags/synthetic.mcap",
        "--topic",
        "/scene/points",
        "--frame",
        "7",
    ]);
    assert!(err.contains("give `--frame` less than 3"), "{err}");
}

/// An MCAP bag with one channel of `schema` holding `messages`, written with the mcap crate.
fn write_bag(schema: &str, messages: &[Vec<u8>]) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    {
        let mut writer = mcap::Writer::new(&mut out).expect("a writer");
        let schema = writer.add_schema(schema, "ros2msg", b"").expect("a schema");
        let channel = writer
            .add_channel(schema, "/p", "cdr", &Default::default())
            .expect("a channel");
        for (i, m) in messages.iter().enumerate() {
            let header = mcap::records::MessageHeader {
                channel_id: channel,
                sequence: i as u32,
                log_time: i as u64,
                publish_time: i as u64,
            };
            writer
                .write_to_known_channel(&header, m)
                .expect("a message");
        }
        writer.finish().expect("finished");
    }
    out.into_inner()
}

#[test]
fn container_errors() {
    let err = Bag::from_bytes(b"# .PCD v0.7\n".to_vec(), "x.mcap").expect_err("not MCAP");
    assert!(matches!(err.kind, BagErrorKind::NotMcap { .. }), "{err}");
    let err = usage(&["graph", "tests/data/real/mug.labels.json.mcap"]);
    assert!(err.contains("cannot read"), "{err}");
    let mug = std::fs::read(data("bags/mug.mcap")).expect("mug.mcap");
    let err = Bag::from_bytes(mug[..mug.len() / 2].to_vec(), "cut.mcap").expect_err("cut off");
    assert!(matches!(err.kind, BagErrorKind::Damaged { .. }), "{err}");
    let strings = write_bag("std_msgs/msg/String", &[vec![0, 1, 0, 0, 1, 0, 0, 0, 0]]);
    let err = Bag::from_bytes(strings, "s.mcap")
        .and_then(|b| b.read(None, Frame::default(), &RAW))
        .expect_err("no cloud");
    assert!(
        matches!(err.kind, BagErrorKind::NoCloudTopic { .. }),
        "{err}"
    );
    assert!(err.to_string().contains("(its topics: `/p`)"), "{err}");
}

/// A PointCloud2 to serialise by hand.
#[derive(Clone)]
struct Msg {
    encapsulation: u16,
    frame_id: Vec<u8>,
    height: u32,
    width: u32,
    fields: Vec<(&'static str, u32, u8)>,
    big_data: bool,
    point_step: u32,
    row_step: u32,
    data: Vec<u8>,
}

impl Msg {
    /// Two points, x y z FLOAT32 with 4 bytes of padding, then label UINT32 (point_step 20).
    fn two_points(big_data: bool) -> Msg {
        let mut data = Vec::new();
        for (p, label) in [([1.0f32, 2.0, 3.0], 5u32), ([-0.5, 0.25, 8.0], 6)] {
            for c in p {
                data.extend(word(c.to_bits(), big_data));
            }
            data.extend([0xAA; 4]);
            data.extend(word(label, big_data));
        }
        Msg {
            encapsulation: 1,
            frame_id: b"map".to_vec(),
            height: 1,
            width: 2,
            fields: vec![("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("label", 16, 6)],
            big_data,
            point_step: 20,
            row_step: 40,
            data,
        }
    }

    /// The CDR bytes: each member aligned to its size from the end of the 4-byte header.
    fn cdr(&self) -> Vec<u8> {
        let big = self.encapsulation == 0;
        let mut m = self.encapsulation.to_be_bytes().to_vec();
        m.extend([0, 0]);
        let u32s = |m: &mut Vec<u8>, v: u32| {
            while !(m.len() - 4).is_multiple_of(4) {
                m.push(0);
            }
            m.extend(word(v, big));
        };
        let bytes = |m: &mut Vec<u8>, b: &[u8]| {
            u32s(m, b.len() as u32);
            m.extend(b);
        };
        u32s(&mut m, 7);
        u32s(&mut m, 9);
        bytes(&mut m, &[self.frame_id.as_slice(), b"\0"].concat());
        u32s(&mut m, self.height);
        u32s(&mut m, self.width);
        u32s(&mut m, self.fields.len() as u32);
        for (name, offset, datatype) in &self.fields {
            bytes(&mut m, &[name.as_bytes(), b"\0"].concat());
            u32s(&mut m, *offset);
            m.push(*datatype);
            u32s(&mut m, 1);
        }
        m.push(u8::from(self.big_data));
        u32s(&mut m, self.point_step);
        u32s(&mut m, self.row_step);
        bytes(&mut m, &self.data);
        m.push(0); // is_dense
        m
    }
}

fn word(v: u32, big: bool) -> [u8; 4] {
    if big {
        v.to_be_bytes()
    } else {
        v.to_le_bytes()
    }
}

fn at() -> MessageAt {
    MessageAt {
        file: "t.mcap".to_owned(),
        topic: "/p".to_owned(),
        index: 4,
    }
}

fn decode(msg: &Msg, options: &ReadOptions) -> Result<LabelledCloud, BagError> {
    let bytes = msg.cdr();
    let decoded = decode_point_cloud2(&bytes, &at())?;
    to_cloud(&decoded, options, &at())
}

#[test]
fn both_cdr_byte_orders_and_both_data_byte_orders_read_alike() {
    let mut clouds = Vec::new();
    for encapsulation in [0, 1] {
        for big_data in [false, true] {
            let msg = Msg {
                encapsulation,
                ..Msg::two_points(big_data)
            };
            let bytes = msg.cdr();
            let decoded = decode_point_cloud2(&bytes, &at()).expect("decodes");
            assert_eq!((decoded.stamp, decoded.frame_id.as_str()), ((7, 9), "map"));
            assert_eq!((decoded.is_bigendian, decoded.is_dense), (big_data, false));
            clouds.push(to_cloud(&decoded, &ReadOptions::default(), &at()).expect("points"));
        }
    }
    assert!(clouds.iter().all(|c| *c == clouds[0]));
    assert_eq!(clouds[0].points[1], Point3::new(-0.5, 0.25, 8.0));
    assert_eq!(clouds[0].labels, vec![5, 6]);
}

#[test]
fn every_message_error_is_located() {
    let two = Msg::two_points(false);
    let err = |msg: Msg| decode(&msg, &ReadOptions::default()).expect_err("an error");
    let place = "t.mcap (at #4 on /p): ";
    let cases: Vec<(BagError, &str)> = vec![
        (
            err(Msg {
                encapsulation: 2,
                ..two.clone()
            }),
            "encapsulation 0x0002 is not plain CDR",
        ),
        (
            err(Msg {
                frame_id: vec![0xFF, 0xFE],
                ..two.clone()
            }),
            "`header.frame_id` is not UTF-8 text",
        ),
        (
            err(Msg {
                fields: two.fields[..2].to_vec(),
                ..two.clone()
            }),
            "the points have no `x`, `y` and `z` fields (their fields: x, y)",
        ),
        (
            err(Msg {
                fields: vec![("x", 0, 3), ("y", 4, 7), ("z", 8, 7)],
                ..two.clone()
            }),
            "field `x` has datatype 3, which secc does not read there",
        ),
        (
            err(Msg {
                fields: vec![("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("label", 4, 7)],
                ..two.clone()
            }),
            "field `label` has datatype 7, which secc does not read there",
        ),
        (
            err(Msg {
                fields: vec![("x", 0, 7), ("y", 4, 7), ("z", 18, 7)],
                ..two.clone()
            }),
            "`z` does not fit the point layout: it ends at byte 22 of a point, but `point_step` is 20",
        ),
        (
            err(Msg {
                row_step: 39,
                ..two.clone()
            }),
            "`row_step` does not fit the point layout: it is 39, less than `width` × `point_step` = 2 × 20 = 40",
        ),
        (
            err(Msg {
                data: two.data[..39].to_vec(),
                ..two.clone()
            }),
            "`data` is cut off: it needs 40 byte(s), 39 remain",
        ),
        (
            err(Msg {
                height: 100_000,
                width: 100_000,
                ..two.clone()
            }),
            "10000000000 points is more than secc reads",
        ),
        (
            err(Msg {
                fields: two.fields[..3].to_vec(),
                ..two.clone()
            }),
            "the points have no `label` field (their fields: x, y, z)",
        ),
    ];
    for (error, message) in cases {
        assert_eq!(error.one_line(), format!("{place}{message}"));
    }
    // Every cut of the message is a truncation, named by the member it cuts.
    let bytes = two.cdr();
    for cut in 0..bytes.len() {
        match decode_point_cloud2(&bytes[..cut], &at()) {
            Err(BagError {
                kind: BagErrorKind::Truncated { .. },
                ..
            }) => {}
            other => panic!("cut at {cut}: {other:?}"),
        }
    }
    let e = decode_point_cloud2(&bytes[..30], &at()).expect_err("cut");
    assert!(e.to_string().contains("`fields` is cut off"), "{e}");
    // A cut member is placed at its byte of the message.
    assert!(
        e.one_line().starts_with("t.mcap (at #4 on /p, byte "),
        "{}",
        e.one_line()
    );
    // The same errors from a bag say where the message is, and exit 2 from the CLI.
    let dir = std::env::temp_dir().join(format!("secc-bags-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temp dir");
    let path = dir.join("cut.mcap");
    let cut = Msg {
        data: two.data[..10].to_vec(),
        ..two.clone()
    }
    .cdr();
    std::fs::write(
        &path,
        write_bag("sensor_msgs/msg/PointCloud2", &[two.cdr(), cut]),
    )
    .expect("written");
    let from_bag = Bag::open(&path)
        .and_then(|b| b.read(None, Frame::Index(1), &ReadOptions::default()))
        .expect_err("cut off");
    let path = path.display().to_string();
    assert_eq!(
        from_bag.one_line(),
        format!("{path} (at #1 on /p): `data` is cut off: it needs 40 byte(s), 10 remain")
    );
    let err = usage(&["graph", &path, "--frame", "1"]);
    assert!(
        err.contains("bag_truncated")
            && err.contains(&format!("{path} (at #1 on /p): `data` is cut")),
        "{err}"
    );
    assert!(ok(&["graph", &path, "--list-topics"]).contains("/p "));
}

/// The bytes the mutations write: CDR's small numbers, datatype codes and the extremes.
const ALPHABET: &[u8] = &[0x00, 0x01, 0x02, 0x03, 0x07, 0x08, 0x10, 0x7F, 0x80, 0xFF];

/// Reads every PointCloud2 frame of a bag, errors and all: only a panic fails.
fn read_all(bytes: &[u8]) {
    let Ok(bag) = Bag::from_bytes(bytes.to_vec(), "m.mcap") else {
        return;
    };
    let topics: Vec<String> = bag
        .topics()
        .iter()
        .filter(|t| t.is_cloud())
        .map(|t| t.name.clone())
        .collect();
    for topic in topics {
        if let Ok(frames) = bag.frames(Some(&topic), &RAW) {
            frames.for_each(drop);
        }
        let _ = bag.read(Some(&topic), Frame::At(0.7), &ReadOptions::default());
    }
}

#[test]
fn mutated_bags_and_messages_never_panic() {
    // The messages themselves, where every length and offset is.
    let synthetic = std::fs::read(data("bags/synthetic.mcap")).expect("synthetic.mcap");
    let messages: Vec<Vec<u8>> = mcap::MessageStream::new(&synthetic)
        .expect("MCAP")
        .filter_map(Result::ok)
        .filter(|m| m.channel.topic.starts_with("/variants/"))
        .map(|m| m.data.into_owned())
        .collect();
    assert_eq!(messages.len(), 8);
    for (i, message) in messages.iter().enumerate() {
        // The members and the first points; the rest of the data as it is.
        let split = message.len().min(400);
        mutate(&message[..split], ALPHABET, 0xBA6 + i as u64, 300, |head| {
            let bytes = [head, &message[split..]].concat();
            if let Ok(decoded) = decode_point_cloud2(&bytes, &at()) {
                let _ = to_cloud(&decoded, &RAW, &at());
            }
        });
    }
    // The containers: uncompressed and zstd chunks, mutated and cut.
    mutate(&synthetic, ALPHABET, 0x5EED, 200, read_all);
    let mug = std::fs::read(data("bags/mug.mcap")).expect("mug.mcap");
    mutate(&mug, ALPHABET, 0x3E6, 30, read_all);
    for cut in (0..synthetic.len()).step_by(997) {
        read_all(&synthetic[..cut]);
    }
}
