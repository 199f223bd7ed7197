//! The point-cloud readers: round trips through every encoding, hand-written files as PCL and
//! other tools write them, what they tolerate as PCL does (with a warning), every error with its
//! location, and a mutation test that feeds truncated and damaged files through the readers.

// A `CloudError` (a cause at a place) is over clippy's 128 bytes; tests return it as it is.
#![allow(clippy::result_large_err)]

use std::path::{Path, PathBuf};

use nalgebra::Point3;
use secc::cloud::{
    CloudError, CloudErrorKind, CloudWarning, LabelNames, LabelledCloud, Location, PcdData,
    PlyFormat, ReadOptions, read_path, read_path_with, read_pcd, read_pcd_with, read_ply,
    read_ply_with, write_pcd, write_ply,
};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/clouds")
        .join(name)
}

/// A deterministic PRNG (splitmix64), so that failures reproduce.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// A cloud whose coordinates are exact in `f32`, with labels from 0 to `u32::MAX`.
fn sample_cloud(n: usize, with_colors: bool) -> LabelledCloud {
    let mut rng = SplitMix(42);
    let coordinate = |rng: &mut SplitMix| (rng.below(4001) as f64 - 2000.0) / 256.0;
    let points: Vec<Point3<f64>> = (0..n)
        .map(|_| {
            Point3::new(
                coordinate(&mut rng),
                coordinate(&mut rng),
                coordinate(&mut rng),
            )
        })
        .collect();
    let labels = (0..n)
        .map(|i| match i % 5 {
            0 => 0,
            4 => u32::MAX,
            k => k as u32 * 100,
        })
        .collect();
    let colors = with_colors.then(|| {
        (0..n)
            .map(|_| {
                [
                    rng.below(256) as u8,
                    rng.below(256) as u8,
                    rng.below(256) as u8,
                ]
            })
            .collect()
    });
    LabelledCloud {
        points,
        labels,
        colors,
        skipped_non_finite: 0,
        viewpoint: Some(Point3::new(0.5, -0.25, 1.0)),
        labelled: true,
        warnings: Vec::new(),
        image_size: None,
    }
}

/// `cloud` as the PLY reader gives it back: PLY has no viewpoint.
fn without_viewpoint(cloud: &LabelledCloud) -> LabelledCloud {
    LabelledCloud {
        viewpoint: None,
        ..cloud.clone()
    }
}

const PCD_ENCODINGS: [PcdData; 3] = [PcdData::Ascii, PcdData::Binary, PcdData::BinaryCompressed];
const PLY_FORMATS: [PlyFormat; 3] = [
    PlyFormat::Ascii,
    PlyFormat::BinaryLittleEndian,
    PlyFormat::BinaryBigEndian,
];

#[test]
fn pcd_round_trips_in_every_encoding() {
    for with_colors in [false, true] {
        let cloud = sample_cloud(200, with_colors);
        for encoding in PCD_ENCODINGS {
            let bytes = write_pcd(&cloud, encoding);
            let back = read_pcd(&bytes, "round.pcd", None).unwrap();
            assert_eq!(back, cloud, "{encoding:?}, colours {with_colors}");
        }
    }
}

#[test]
fn ply_round_trips_in_every_format() {
    for with_colors in [false, true] {
        let mut cloud = sample_cloud(200, with_colors);
        // PLY keeps doubles, so coordinates that `f32` cannot hold survive too.
        cloud.points[1] = Point3::new(0.1, 1.0 / 3.0, -1e-300);
        for format in PLY_FORMATS {
            let bytes = write_ply(&cloud, format);
            let back = read_ply(&bytes, "round.ply", None).unwrap();
            assert_eq!(
                back,
                without_viewpoint(&cloud),
                "{format:?}, colours {with_colors}"
            );
        }
    }
}

/// `bytes` with the header's line ends turned into `\r\n`.
fn crlf_header(bytes: &[u8]) -> Vec<u8> {
    let end = header_len(bytes);
    let header = String::from_utf8(bytes[..end].to_vec())
        .unwrap()
        .replace('\n', "\r\n");
    [header.as_bytes(), &bytes[end..]].concat()
}

#[test]
fn windows_line_ends_are_read() {
    let cloud = sample_cloud(20, true);
    for encoding in PCD_ENCODINGS {
        let bytes = crlf_header(&write_pcd(&cloud, encoding));
        assert_eq!(
            read_pcd(&bytes, "crlf.pcd", None).unwrap(),
            cloud,
            "{encoding:?}"
        );
    }
    for format in PLY_FORMATS {
        let bytes = crlf_header(&write_ply(&cloud, format));
        assert_eq!(
            read_ply(&bytes, "crlf.ply", None).unwrap(),
            without_viewpoint(&cloud),
            "{format:?}"
        );
    }
}

#[test]
fn writers_are_deterministic() {
    let cloud = sample_cloud(50, true);
    for encoding in PCD_ENCODINGS {
        assert_eq!(write_pcd(&cloud, encoding), write_pcd(&cloud, encoding));
    }
    for format in PLY_FORMATS {
        assert_eq!(write_ply(&cloud, format), write_ply(&cloud, format));
    }
}

#[test]
fn compressed_pcd_is_smaller_for_repetitive_data() {
    let mut cloud = sample_cloud(2000, false);
    cloud.labels.iter_mut().for_each(|l| *l = 3);
    let binary = write_pcd(&cloud, PcdData::Binary).len();
    let compressed = write_pcd(&cloud, PcdData::BinaryCompressed).len();
    assert!(compressed < binary * 9 / 10, "{compressed} vs {binary}");
}

#[test]
fn reads_an_ascii_pcd_as_pcl_writes_it() {
    let cloud = read_path(&data("pcl_xyzrgbnormal_label.pcd"), None).unwrap();
    let f = |v: f32| f64::from(v);
    assert_eq!(
        cloud.points,
        vec![
            Point3::new(0.25, -1.5, 2.0),
            Point3::new(0.5, -1.25, 2.0),
            Point3::new(f(0.1), 3.5, -0.0),
            Point3::new(-0.125, 0.75, 1.5),
        ]
    );
    assert_eq!(cloud.labels, vec![1, 1, 2, 2]);
    assert_eq!(
        cloud.colors,
        Some(vec![
            [0, 0, 255],
            [255, 0, 0],
            [0, 255, 0],
            [0x10, 0x20, 0x30]
        ])
    );
    assert_eq!(
        cloud.skipped_non_finite, 2,
        "one NaN point, one infinite point"
    );
    let segments = cloud.segments();
    assert_eq!(segments.keys().copied().collect::<Vec<_>>(), vec![1, 2]);
    assert_eq!(
        segments[&2],
        vec![
            Point3::new(f(0.1), 3.5, -0.0),
            Point3::new(-0.125, 0.75, 1.5)
        ]
    );
}

/// Fields `x y z _ rgb label fpfh _` as PCL lays out an aligned point: padding after xyz, a
/// `COUNT 3` descriptor and trailing padding; 40 bytes a point.
const PADDED_HEADER: &str = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n\
    FIELDS x y z _ rgb label fpfh _\nSIZE 4 4 4 1 4 4 4 1\nTYPE F F F U F U F U\n\
    COUNT 1 1 1 4 1 1 3 4\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\n";

/// The three points of [`PADDED_HEADER`]: field values as raw bytes, in field order.
fn padded_fields() -> Vec<Vec<Vec<u8>>> {
    let xyz = [[1.0f32, 2.0, 3.0], [-1.0, 0.5, 0.25], [7.0, 8.0, 9.0]];
    let rgb = [0x00ff_8000u32, 0x0000_00ff, 0x0012_3456];
    let label = [4u32, 4, 11];
    (0..3)
        .map(|i| {
            let fpfh: Vec<u8> = [0.5f32, f32::NAN, 1e30]
                .iter()
                .flat_map(|v| v.to_le_bytes())
                .collect();
            vec![
                xyz[i][0].to_le_bytes().to_vec(),
                xyz[i][1].to_le_bytes().to_vec(),
                xyz[i][2].to_le_bytes().to_vec(),
                vec![0xaa; 4],
                rgb[i].to_le_bytes().to_vec(),
                label[i].to_le_bytes().to_vec(),
                fpfh,
                vec![0xbb; 4],
            ]
        })
        .collect()
}

fn padded_binary() -> Vec<u8> {
    let mut bytes = format!("{PADDED_HEADER}DATA binary\n").into_bytes();
    for point in padded_fields() {
        bytes.extend(point.concat());
    }
    bytes
}

/// LZF with literal runs only: valid, if not small, and independent of the crate's compressor.
fn lzf_literals(raw: &[u8]) -> Vec<u8> {
    raw.chunks(32)
        .flat_map(|run| std::iter::once(run.len() as u8 - 1).chain(run.iter().copied()))
        .collect()
}

fn padded_compressed() -> Vec<u8> {
    let points = padded_fields();
    let mut raw = Vec::new();
    for field in 0..points[0].len() {
        for point in &points {
            raw.extend(&point[field]);
        }
    }
    let stream = lzf_literals(&raw);
    let mut bytes = format!("{PADDED_HEADER}DATA binary_compressed\n").into_bytes();
    bytes.extend((stream.len() as u32).to_le_bytes());
    bytes.extend((raw.len() as u32).to_le_bytes());
    bytes.extend(stream);
    bytes
}

#[test]
fn reads_padded_binary_pcd_in_both_binary_encodings() {
    for bytes in [padded_binary(), padded_compressed()] {
        let cloud = read_pcd(&bytes, "padded.pcd", None).unwrap();
        assert_eq!(
            cloud.points,
            vec![
                Point3::new(1.0, 2.0, 3.0),
                Point3::new(-1.0, 0.5, 0.25),
                Point3::new(7.0, 8.0, 9.0)
            ]
        );
        assert_eq!(cloud.labels, vec![4, 4, 11]);
        assert_eq!(
            cloud.colors,
            Some(vec![[0xff, 0x80, 0], [0, 0, 0xff], [0x12, 0x34, 0x56]])
        );
        assert_eq!(
            cloud.skipped_non_finite, 0,
            "a NaN in a skipped field is no NaN point"
        );
    }
}

#[test]
fn pcd_label_field_can_be_chosen() {
    let text = "FIELDS x y z segment\nSIZE 4 4 4 2\nTYPE F F F U\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3 9\n";
    let cloud = read_pcd(text.as_bytes(), "seg.pcd", Some("segment")).unwrap();
    assert_eq!(cloud.labels, vec![9]);
    assert_eq!(cloud.colors, None);
}

#[test]
fn reads_a_ply_with_faces_and_edges() {
    let cloud = read_path(&data("mesh_with_faces.ply"), None).unwrap();
    assert_eq!(
        cloud.points,
        vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(0.5, 0.5, 1.25),
            Point3::new(-2.5, 4.0, 0.125),
        ]
    );
    assert_eq!(cloud.labels, vec![7, 7, 7, 9, 0]);
    assert_eq!(
        cloud.colors,
        Some(vec![
            [255, 0, 0],
            [0, 255, 0],
            [0, 0, 255],
            [10, 20, 30],
            [1, 2, 3]
        ])
    );
}

/// A big-endian PLY whose faces come before the vertices, with a float label named `segment`
/// and float colours.
fn faces_first_big_endian() -> Vec<u8> {
    let mut bytes = b"ply\nformat binary_big_endian 1.0\nelement face 2\n\
        property list uchar int vertex_indices\nelement vertex 2\nproperty double x\n\
        property double y\nproperty double z\nproperty float segment\nproperty float red\n\
        property float green\nproperty float blue\nproperty list int16 uchar tags\nend_header\n"
        .to_vec();
    for face in [&[0i32, 1, 1][..], &[1, 0, 1, 0]] {
        bytes.push(face.len() as u8);
        face.iter().for_each(|i| bytes.extend(i.to_be_bytes()));
    }
    for (xyz, label, rgb, tags) in [
        (
            [1.5f64, -2.0, 0.1],
            3.0f32,
            [1.0f32, 0.0, 0.5],
            &[9u8, 8][..],
        ),
        ([0.0, 1e10, -7.25], 5.0, [0.2, 0.4, 0.6], &[]),
    ] {
        xyz.iter().for_each(|c| bytes.extend(c.to_be_bytes()));
        bytes.extend(label.to_be_bytes());
        rgb.iter().for_each(|c| bytes.extend(c.to_be_bytes()));
        bytes.extend((tags.len() as i16).to_be_bytes());
        bytes.extend(tags);
    }
    bytes
}

#[test]
fn reads_binary_ply_with_elements_before_the_vertices() {
    let cloud = read_ply(&faces_first_big_endian(), "faces.ply", Some("segment")).unwrap();
    assert_eq!(
        cloud.points,
        vec![Point3::new(1.5, -2.0, 0.1), Point3::new(0.0, 1e10, -7.25)]
    );
    assert_eq!(cloud.labels, vec![3, 5]);
    assert_eq!(cloud.colors, Some(vec![[255, 0, 128], [51, 102, 153]]));
}

#[test]
fn non_finite_points_are_skipped_and_counted() {
    let mut cloud = sample_cloud(10, true);
    cloud.points[2].x = f64::NAN;
    cloud.points[5].z = f64::INFINITY;
    cloud.points[9].y = f64::NEG_INFINITY;
    let mut expected = cloud.clone();
    for i in [9, 5, 2] {
        expected.points.remove(i);
        expected.labels.remove(i);
        expected.colors.as_mut().unwrap().remove(i);
    }
    expected.skipped_non_finite = 3;
    for encoding in PCD_ENCODINGS {
        let back = read_pcd(&write_pcd(&cloud, encoding), "nan.pcd", None).unwrap();
        assert_eq!(back, expected, "{encoding:?}");
    }
    for format in PLY_FORMATS {
        let back = read_ply(&write_ply(&cloud, format), "nan.ply", None).unwrap();
        assert_eq!(back, without_viewpoint(&expected), "{format:?}");
    }
}

#[test]
fn read_path_chooses_by_extension() {
    let dir = std::env::temp_dir().join(format!("secc-cloud-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cloud = sample_cloud(5, false);
    let upper = dir.join("cloud.PCD");
    std::fs::write(&upper, write_pcd(&cloud, PcdData::Binary)).unwrap();
    assert_eq!(read_path(&upper, None).unwrap(), cloud);
    let xyz = dir.join("cloud.xyz");
    std::fs::write(&xyz, "1 2 3\n").unwrap();
    let message = read_path(&xyz, None).unwrap_err().one_line();
    assert_eq!(
        message,
        format!("{}: unsupported point-cloud extension `xyz`", xyz.display())
    );
    let missing = dir.join("missing.ply");
    assert!(matches!(
        read_path(&missing, None),
        Err(CloudError {
            kind: CloudErrorKind::Io { .. },
            ..
        })
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---- errors: each cause, with its message, file name and place ----

const XYZL: &str = "VERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n\
    WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\n";

fn pcd_error(bytes: &[u8]) -> String {
    read_pcd(bytes, "t.pcd", None).unwrap_err().one_line()
}

fn ply_error(bytes: &[u8], label_field: Option<&str>) -> String {
    read_ply(bytes, "t.ply", label_field)
        .unwrap_err()
        .one_line()
}

/// `XYZL` with one header line replaced.
fn xyzl_with(key: &str, line: &str) -> String {
    XYZL.lines()
        .map(|l| {
            if l.split(' ').next() == Some(key) {
                line
            } else {
                l
            }
        })
        .map(|l| format!("{l}\n"))
        .collect()
}

#[test]
fn pcd_header_errors() {
    let cases: Vec<(String, &str)> = vec![
        (
            format!("{XYZL}DATA zip\n"),
            "t.pcd:10:6: unknown `DATA` kind `zip`",
        ),
        (
            xyzl_with("TYPE", "TYPE F F X U") + "DATA ascii\n",
            "t.pcd:4:10: field `z` has unknown type `X` of size 4",
        ),
        (
            xyzl_with("SIZE", "SIZE 4 4 2 4") + "DATA ascii\n",
            "t.pcd:4:10: field `z` has unknown type `F` of size 2",
        ),
        (
            xyzl_with("FIELDS", "FIELDS a y z label") + "DATA ascii\n",
            "t.pcd:2:1: no `x` coordinate (the fields are `a`, `y`, `z`, `label`)",
        ),
        (
            xyzl_with("FIELDS", "FIELDS x y z intensity") + "DATA ascii\n",
            "t.pcd:2:1: no label field `label` (the fields are `x`, `y`, `z`, `intensity`)",
        ),
        (
            xyzl_with("POINTS", "POINTS 3") + "DATA ascii\n",
            "t.pcd:9:8: `WIDTH` 2 × `HEIGHT` 1 does not match `POINTS` 3",
        ),
        (
            xyzl_with("SIZE", "SIZE 4 4 4") + "DATA ascii\n",
            "t.pcd:3:1: `SIZE` lists 3 entries but `FIELDS` lists 4",
        ),
        (
            xyzl_with("TYPE", "TYPE F F F U U") + "DATA ascii\n",
            "t.pcd:4:1: `TYPE` lists 5 entries but `FIELDS` lists 4",
        ),
        (
            xyzl_with("COUNT", "COUNT 1 1 1") + "DATA ascii\n",
            "t.pcd:5:1: `COUNT` lists 3 entries but `FIELDS` lists 4",
        ),
        (
            xyzl_with("COUNT", "COUNT 1 3 1 1") + "DATA ascii\n",
            "t.pcd:2:10: field `y` must hold one value per point, but is `COUNT` 3",
        ),
        (
            xyzl_with("COUNT", "COUNT 1 1 0 1") + "DATA ascii\n",
            "t.pcd:5:11: bad `COUNT` value `0`: expected a positive whole number",
        ),
        (
            xyzl_with("WIDTH", "WIDTH two") + "DATA ascii\n",
            "t.pcd:6:7: bad `WIDTH` value `two`: expected a whole number of points",
        ),
        (
            xyzl_with("VIEWPOINT", "VIEWPOINT 0 0 0 1 0 0") + "DATA ascii\n",
            "t.pcd:8:1: malformed header line `VIEWPOINT 0 0 0 1 0 0`: expected VIEWPOINT tx ty tz qw qx qy qz",
        ),
        (
            xyzl_with("VERSION", "VERSION 99") + "DATA ascii\n",
            "t.pcd:1:9: bad `VERSION` value `99`: expected 0.7 (or 0.6, 0.5: the versions PCL writes)",
        ),
        (
            xyzl_with("FIELDS", "FIELDS x y x label") + "DATA ascii\n",
            "t.pcd:2:12: field `x` is declared twice",
        ),
        (
            format!("{XYZL}COLOR red\nDATA ascii\n"),
            "t.pcd:10:1: unknown header keyword `COLOR`",
        ),
        (
            format!("{XYZL}WIDTH 2\nDATA ascii\n"),
            "t.pcd:10:1: `WIDTH` appears again (first on line 6)",
        ),
        (XYZL.to_owned(), "t.pcd: the header has no `DATA` line"),
        (
            xyzl_with("FIELDS", "# no fields") + "DATA ascii\n",
            "t.pcd: the header has no `FIELDS` line",
        ),
        (
            "FIELDS x y z label rgb\nSIZE 4 4 4 4 1\nTYPE F F F U U\nWIDTH 1\nDATA ascii\n"
                .to_owned(),
            "t.pcd:1:20: field `rgb` has type `U1`, but must be a 4-byte `F` or `U` field holding a packed 0xRRGGBB",
        ),
    ];
    for (text, expected) in cases {
        assert_eq!(pcd_error(text.as_bytes()), expected, "for\n{text}");
    }
    let mut not_text = b"VERSION 0.7\nFIELDS x y \xff z\n".to_vec();
    not_text.extend(b"DATA ascii\n");
    assert_eq!(
        pcd_error(&not_text),
        "t.pcd:2:12: this line is not text (invalid UTF-8)"
    );
}

#[test]
fn pcd_ascii_data_errors() {
    let ascii = |body: &str| format!("{XYZL}DATA ascii\n{body}");
    let cases = [
        (
            "0.1 0.2 abc 1\n1 1 1 1\n",
            "t.pcd:11:9: `abc` is not a valid 32-bit float",
        ),
        (
            "0.1 0.2 0.3 -1\n1 1 1 1\n",
            "t.pcd:11:13: `-1` is not a valid unsigned 32-bit integer",
        ),
        (
            "1 2 3 4\n1 2 3\n",
            "t.pcd:12:1: expected 4 values on this line, found 3",
        ),
        (
            "1 2 3 4\n1 2 3 4 5 6\n",
            "t.pcd:12:1: expected 4 values on this line, found 6",
        ),
        ("1 2 3 4\n", "t.pcd:12:1: expected 2 point lines, found 1"),
    ];
    for (body, expected) in cases {
        assert_eq!(pcd_error(ascii(body).as_bytes()), expected, "for\n{body}");
    }
    let float_label = xyzl_with("TYPE", "TYPE F F F F") + "DATA ascii\n1 2 3 4\n1 2 3 2.5\n";
    assert_eq!(
        pcd_error(float_label.as_bytes()),
        "t.pcd:12:7: label `2.5` is not a whole number from 0 to 4294967295"
    );
}

#[test]
fn pcd_binary_data_errors() {
    let header_len = format!("{XYZL}DATA binary\n").len();
    let cloud = sample_cloud(2, false);
    let binary = write_pcd(&cloud, PcdData::Binary);
    let start = binary.len() - 32;
    assert_eq!(
        pcd_error(&binary[..binary.len() - 1]),
        format!("t.pcd (at byte {start}): truncated point data: expected 32 bytes, found 31")
    );
    let mut float_label =
        format!("{}DATA binary\n", xyzl_with("TYPE", "TYPE F F F F")).into_bytes();
    for value in [1.0f32, 2.0, 3.0, 4.0, 1.0, 2.0, 3.0, -4.0] {
        float_label.extend(value.to_le_bytes());
    }
    assert_eq!(
        pcd_error(&float_label),
        format!(
            "t.pcd (at point 1, field `label`, byte {}): label `-4` is not a whole number from 0 to 4294967295",
            header_len + 28
        )
    );
}

#[test]
fn pcd_compressed_data_errors() {
    let header = format!("{XYZL}DATA binary_compressed\n").into_bytes();
    let start = header.len();
    let with = |tail: &[u8]| [header.as_slice(), tail].concat();
    let sizes = |compressed: u32, raw: u32| [compressed.to_le_bytes(), raw.to_le_bytes()].concat();
    assert_eq!(
        pcd_error(&with(&[1, 0, 0])),
        format!(
            "t.pcd (at byte {start}): truncated compressed block sizes: expected 8 bytes, found 3"
        )
    );
    assert_eq!(
        pcd_error(&with(&sizes(10, 31))),
        format!(
            "t.pcd (at byte {}): bad LZF stream: the block decodes to 31 bytes, but the header declares 2 points of 16 bytes (32 bytes)",
            start + 4
        )
    );
    assert_eq!(
        pcd_error(&with(&[sizes(10, 32), vec![0; 4]].concat())),
        format!(
            "t.pcd (at byte {}): truncated compressed block: expected 10 bytes, found 4",
            start + 8
        )
    );
    // A literal of 31 bytes, then a reference 2000 bytes back: before the start of the output.
    let mut stream = vec![30];
    stream.extend([0; 31]);
    stream.extend([0x27, 0xcf]);
    assert_eq!(
        pcd_error(&with(&[sizes(stream.len() as u32, 32), stream].concat())),
        format!(
            "t.pcd (at byte {}): bad LZF stream: back reference 2000 bytes back, but only 31 bytes are decoded",
            start + 8 + 32
        )
    );
    let mut float_label = format!(
        "{}DATA binary_compressed\n",
        xyzl_with("TYPE", "TYPE F F F F")
    )
    .into_bytes();
    let raw: Vec<u8> = [1.0f32, 1.0, 2.0, 2.0, 3.0, 3.0, 4.0, 0.5]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let stream = lzf_literals(&raw);
    float_label.extend(sizes(stream.len() as u32, 32));
    float_label.extend(stream);
    assert_eq!(
        pcd_error(&float_label),
        "t.pcd (at point 1, field `label`): label `0.5` is not a whole number from 0 to 4294967295"
    );
}

// ---- what PCL tolerates is read, with a located and counted warning ----

/// Reads `bytes` as PCD, which must succeed.
fn pcd_ok(bytes: &[u8]) -> LabelledCloud {
    read_pcd(bytes, "t.pcd", None).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn padded_binary_compressed_pcd_reads_with_one_warning() {
    let cloud = sample_cloud(40, true);
    let written = write_pcd(&cloud, PcdData::BinaryCompressed);
    // PCL pads its compressed files after the LZF stream (its raw test cloud has 3901 bytes).
    let mut padded = written.clone();
    padded.extend(vec![0; 3901]);
    let back = pcd_ok(&padded);
    let warning = CloudWarning::TrailingBytes {
        file: "t.pcd".into(),
        at: Location::Byte(written.len()),
        bytes: 3901,
    };
    assert_eq!(back.warnings, vec![warning.clone()]);
    assert_eq!(
        LabelledCloud {
            warnings: Vec::new(),
            ..back
        },
        cloud
    );
    assert_eq!(
        warning.to_string(),
        format!(
            "`t.pcd`: byte {}: ignored 3901 bytes after the declared data (PCL pads binary_compressed files)",
            written.len()
        )
    );
    // The hand-made LZF of the padded-record file, padded by one byte.
    let mut literal = padded_compressed();
    let end = literal.len();
    literal.push(0xee);
    assert_eq!(
        read_pcd(&literal, "t.pcd", None).unwrap().warnings,
        vec![CloudWarning::TrailingBytes {
            file: "t.pcd".into(),
            at: Location::Byte(end),
            bytes: 1,
        }]
    );
}

#[test]
fn binary_pcd_with_trailing_bytes_reads_with_one_warning() {
    let cloud = sample_cloud(2, false);
    let binary = write_pcd(&cloud, PcdData::Binary);
    let mut longer = binary.clone();
    longer.extend([0, 0, 0]);
    let back = pcd_ok(&longer);
    assert_eq!(back.points, cloud.points);
    assert_eq!(
        back.warnings,
        vec![CloudWarning::TrailingBytes {
            file: "t.pcd".into(),
            at: Location::Byte(binary.len()),
            bytes: 3,
        }]
    );
    assert_eq!(
        back.warnings[0].to_string(),
        format!(
            "`t.pcd`: byte {}: ignored 3 bytes after the declared data (PCL pads binary_compressed files)",
            binary.len()
        )
    );
}

#[test]
fn ascii_pcd_with_surplus_lines_reads_with_a_warning() {
    let one = format!("{XYZL}DATA ascii\n1 2 3 4\n1 2 3 5\n\n0.5 0.5 0.5 6\n");
    let cloud = pcd_ok(one.as_bytes());
    assert_eq!(cloud.labels, vec![4, 5]);
    let warning = CloudWarning::SurplusLines {
        file: "t.pcd".into(),
        at: Location::Line {
            line: 14,
            column: 1,
        },
        lines: 1,
    };
    assert_eq!(cloud.warnings, vec![warning.clone()]);
    assert_eq!(
        warning.to_string(),
        "`t.pcd`: 14:1: ignored 1 line after the declared data (PCL reads only the points the header declares)"
    );
    // Surplus lines are counted, not parsed (PCL does not read them either); blank ones are not
    // counted.
    let more = format!("{XYZL}DATA ascii\n1 2 3 4\n1 2 3 4\n\n1 2 3 4\nnot a point\n\n");
    assert_eq!(
        pcd_ok(more.as_bytes()).warnings,
        vec![CloudWarning::SurplusLines {
            file: "t.pcd".into(),
            at: Location::Line {
                line: 14,
                column: 1
            },
            lines: 2,
        }]
    );
    // Trailing blank lines are no surplus.
    let blank = format!("{XYZL}DATA ascii\n1 2 3 4\n1 2 3 4\n\n \n");
    assert_eq!(pcd_ok(blank.as_bytes()).warnings, Vec::new());
}

#[test]
fn ply_trailing_data_is_a_warning() {
    let cloud = sample_cloud(2, false);
    let binary = write_ply(&cloud, PlyFormat::BinaryLittleEndian);
    let mut longer = binary.clone();
    longer.push(0);
    let back = read_ply(&longer, "t.ply", None).unwrap();
    assert_eq!(back.points, cloud.points);
    assert_eq!(
        back.warnings,
        vec![CloudWarning::TrailingBytes {
            file: "t.ply".into(),
            at: Location::Byte(binary.len()),
            bytes: 1,
        }]
    );
    let ascii = format!(
        "ply\nformat ascii 1.0\n{VERTEX_XYZL}element face 2\nproperty list char int vertex_indices\n\
         end_header\n1 2 3 4\n3 0 0 0\n1 0\n1 0\n"
    );
    let back = read_ply(ascii.as_bytes(), "t.ply", None).unwrap();
    assert_eq!(back.labels, vec![4]);
    assert_eq!(
        back.warnings,
        vec![CloudWarning::SurplusLines {
            file: "t.ply".into(),
            at: Location::Line {
                line: 14,
                column: 1
            },
            lines: 1,
        }]
    );
}

#[test]
fn files_shorter_than_declared_are_still_errors() {
    let cloud = sample_cloud(3, true);
    for encoding in PCD_ENCODINGS {
        let bytes = write_pcd(&cloud, encoding);
        // The last byte of an ascii file is its final newline: drop the last value instead.
        let cut = if encoding == PcdData::Ascii {
            let text = String::from_utf8(bytes.clone()).unwrap();
            text.trim_end().rsplit_once('\n').unwrap().0.len() + 1
        } else {
            bytes.len() - 1
        };
        let error = read_pcd(&bytes[..cut], "t.pcd", None).unwrap_err();
        assert!(
            matches!(
                error.kind,
                CloudErrorKind::Truncated { .. } | CloudErrorKind::RowCount { .. }
            ),
            "{encoding:?}: {error}"
        );
    }
    let compressed = write_pcd(&cloud, PcdData::BinaryCompressed);
    let start = header_len(&compressed) + 8;
    let stream = compressed.len() - start;
    assert_eq!(
        pcd_error(&compressed[..compressed.len() - 2]),
        format!(
            "t.pcd (at byte {start}): truncated compressed block: expected {stream} bytes, found {}",
            stream - 2
        )
    );
    for format in [PlyFormat::BinaryLittleEndian, PlyFormat::BinaryBigEndian] {
        let bytes = write_ply(&cloud, format);
        let error = read_ply(&bytes[..bytes.len() - 1], "t.ply", None).unwrap_err();
        assert!(
            matches!(error.kind, CloudErrorKind::Truncated { .. }),
            "{format:?}: {error}"
        );
    }
}

/// An organized 2 × 2 `x y z rgba` cloud without labels, as PCL's raw test clouds are (one point
/// without depth), in `encoding`; the compressed one padded as PCL pads it.
fn raw_xyz_rgba(encoding: PcdData) -> Vec<u8> {
    let points = [
        [0.25f32, -0.5, 1.0],
        [f32::NAN, f32::NAN, f32::NAN],
        [0.5, 0.5, 1.25],
        [-1.0, 0.0, 2.0],
    ];
    let rgba = [0xff10_2030u32, 0, 0xff00_ff00, 0xffff_ffff];
    let mut bytes = format!(
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z rgba\n\
         SIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT 2\nVIEWPOINT 0 0 0 0 1 0 0\n\
         POINTS 4\nDATA {}\n",
        match encoding {
            PcdData::Ascii => "ascii",
            PcdData::Binary => "binary",
            PcdData::BinaryCompressed => "binary_compressed",
        }
    )
    .into_bytes();
    match encoding {
        PcdData::Ascii => {
            for (p, c) in points.iter().zip(rgba) {
                bytes.extend(format!("{} {} {} {c}\n", p[0], p[1], p[2]).bytes());
            }
        }
        PcdData::Binary => {
            for (p, c) in points.iter().zip(rgba) {
                p.iter().for_each(|v| bytes.extend(v.to_le_bytes()));
                bytes.extend(c.to_le_bytes());
            }
        }
        PcdData::BinaryCompressed => {
            let mut raw = Vec::new();
            for axis in 0..3 {
                points
                    .iter()
                    .for_each(|p| raw.extend(p[axis].to_le_bytes()));
            }
            rgba.iter().for_each(|c| raw.extend(c.to_le_bytes()));
            let stream = lzf_literals(&raw);
            bytes.extend((stream.len() as u32).to_le_bytes());
            bytes.extend((raw.len() as u32).to_le_bytes());
            bytes.extend(stream);
            bytes.extend([0; 16]);
        }
    }
    bytes
}

#[test]
fn unlabelled_clouds_read_when_labels_are_not_required() {
    let raw = ReadOptions {
        label_field: None,
        require_labels: false,
    };
    for encoding in PCD_ENCODINGS {
        let bytes = raw_xyz_rgba(encoding);
        let cloud = read_pcd_with(&bytes, "raw.pcd", &raw).unwrap_or_else(|e| panic!("{e}"));
        assert!(!cloud.labelled, "{encoding:?}");
        assert_eq!(cloud.labels, vec![0; 3], "{encoding:?}");
        assert_eq!(
            cloud.points,
            vec![
                Point3::new(0.25, -0.5, 1.0),
                Point3::new(0.5, 0.5, 1.25),
                Point3::new(-1.0, 0.0, 2.0)
            ],
            "{encoding:?}"
        );
        assert_eq!(
            cloud.colors,
            Some(vec![[0x10, 0x20, 0x30], [0, 0xff, 0], [0xff, 0xff, 0xff]])
        );
        assert_eq!(cloud.skipped_non_finite, 1);
        assert_eq!(cloud.viewpoint, Some(Point3::origin()));
        let padded = encoding == PcdData::BinaryCompressed;
        assert_eq!(cloud.warnings.len(), usize::from(padded), "{encoding:?}");
        // Required (the default, and `read_pcd`), the missing field is an error.
        for error in [
            read_pcd_with(&bytes, "raw.pcd", &ReadOptions::default()).unwrap_err(),
            read_pcd(&bytes, "raw.pcd", None).unwrap_err(),
        ] {
            assert_eq!(
                error.one_line(),
                "raw.pcd:3:1: no label field `label` (the fields are `x`, `y`, `z`, `rgba`)"
            );
        }
        // A field named explicitly must exist, required or not.
        let named = ReadOptions {
            label_field: Some("segment"),
            require_labels: false,
        };
        assert!(matches!(
            read_pcd_with(&bytes, "raw.pcd", &named),
            Err(CloudError {
                kind: CloudErrorKind::MissingLabelField { .. },
                ..
            })
        ));
    }
    // A file with labels is labelled, whether they are required or not.
    let labelled = write_pcd(&sample_cloud(5, false), PcdData::Binary);
    assert!(read_pcd_with(&labelled, "l.pcd", &raw).unwrap().labelled);
    assert!(read_pcd(&labelled, "l.pcd", None).unwrap().labelled);

    let ply = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n\
               property float z\nend_header\n1 2 3\n4 5 6\n";
    let cloud = read_ply_with(ply.as_bytes(), "raw.ply", &raw).unwrap();
    assert!(!cloud.labelled);
    assert_eq!(cloud.labels, vec![0, 0]);
    assert_eq!(cloud.viewpoint, None);
    assert!(matches!(
        read_ply(ply.as_bytes(), "raw.ply", None),
        Err(CloudError {
            kind: CloudErrorKind::MissingLabelField { .. },
            ..
        })
    ));
    let with_labels = write_ply(&sample_cloud(3, true), PlyFormat::BinaryBigEndian);
    assert!(read_ply_with(&with_labels, "l.ply", &raw).unwrap().labelled);

    let dir = std::env::temp_dir().join(format!("secc-raw-cloud-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("raw.pcd");
    std::fs::write(&path, raw_xyz_rgba(PcdData::BinaryCompressed)).unwrap();
    let cloud = read_path_with(&path, &raw).unwrap();
    assert_eq!((cloud.len(), cloud.labelled), (3, false));
    assert!(matches!(
        read_path(&path, None),
        Err(CloudError {
            kind: CloudErrorKind::MissingLabelField { .. },
            ..
        })
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn pcd_viewpoint_translation_is_kept() {
    let at = |line: &str| {
        let text = xyzl_with("VIEWPOINT", line) + "DATA ascii\n1 2 3 4\n1 2 3 4\n";
        pcd_ok(text.as_bytes()).viewpoint
    };
    assert_eq!(
        at("VIEWPOINT 0.5 -1 2e-3 0 1 0 0"),
        Some(Point3::new(0.5, -1.0, 2e-3))
    );
    assert_eq!(at("# no viewpoint"), None);
    // The writer keeps it (its rotation is not kept: the cloud has none).
    let cloud = sample_cloud(3, false);
    for encoding in PCD_ENCODINGS {
        let back = pcd_ok(&write_pcd(&cloud, encoding));
        assert_eq!(back.viewpoint, cloud.viewpoint, "{encoding:?}");
    }
    let ply = write_ply(&cloud, PlyFormat::Ascii);
    assert_eq!(read_ply(&ply, "t.ply", None).unwrap().viewpoint, None);
}

#[test]
fn non_finite_viewpoints_are_refused() {
    let cases = [
        (
            "VIEWPOINT nan 0 0 1 0 0 0",
            "t.pcd:8:11: bad `VIEWPOINT` value `nan`: expected a finite number",
        ),
        (
            "VIEWPOINT 0 0 inf 1 0 0 0",
            "t.pcd:8:15: bad `VIEWPOINT` value `inf`: expected a finite number",
        ),
        (
            "VIEWPOINT 0 0 0 1 0 0 -Infinity",
            "t.pcd:8:23: bad `VIEWPOINT` value `-Infinity`: expected a finite number",
        ),
        (
            "VIEWPOINT 0 0 0 1 0 0 x",
            "t.pcd:8:23: bad `VIEWPOINT` value `x`: expected a finite number",
        ),
    ];
    for (line, expected) in cases {
        let text = xyzl_with("VIEWPOINT", line) + "DATA ascii\n1 2 3 4\n1 2 3 4\n";
        assert_eq!(pcd_error(text.as_bytes()), expected, "for {line}");
    }
}

const VERTEX_XYZL: &str = "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n\
    property uint label\n";

#[test]
fn ply_header_errors() {
    let cases: Vec<(String, Option<&str>, &str)> = vec![
        ("PLY\nformat ascii 1.0\nend_header\n".into(), None, "t.ply:1:1: not a PLY file (the first line must be `ply`)"),
        (
            format!("ply\nformat binary_middle_endian 1.0\n{VERTEX_XYZL}end_header\n"),
            None,
            "t.ply:2:8: unsupported PLY format `binary_middle_endian 1.0`",
        ),
        (
            format!("ply\nformat ascii 2.0\n{VERTEX_XYZL}end_header\n"),
            None,
            "t.ply:2:8: unsupported PLY format `ascii 2.0`",
        ),
        (
            "ply\nformat ascii\nend_header\n".into(),
            None,
            "t.ply:2:1: malformed header line `format ascii`: expected format ascii 1.0",
        ),
        (
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n".into(),
            None,
            "t.ply:4:10: unknown property type `float128`",
        ),
        (
            "ply\nformat ascii 1.0\nproperty float x\nend_header\n".into(),
            None,
            "t.ply:3:1: malformed header line `property float x`: expected element <name> <count>",
        ),
        (
            "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n".into(),
            None,
            "t.ply: the header has no `element vertex` line",
        ),
        (format!("ply\nformat ascii 1.0\n{VERTEX_XYZL}"), None, "t.ply: the header has no `end_header` line"),
        (format!("ply\n{VERTEX_XYZL}end_header\n"), None, "t.ply: the header has no `format` line"),
        (
            format!("ply\nformat ascii 1.0\n{VERTEX_XYZL}end_header\n"),
            Some("segment"),
            "t.ply:3:1: no label field `segment` (the fields are `x`, `y`, `z`, `label`)",
        ),
        (
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float z\nend_header\n".into(),
            None,
            "t.ply:3:1: no `y` coordinate (the fields are `x`, `z`)",
        ),
        (
            format!("ply\nformat ascii 1.0\n{VERTEX_XYZL}property uchar red\nproperty uchar green\nend_header\n"),
            None,
            "t.ply:3:1: colour channel `blue` is missing (the fields are `x`, `y`, `z`, `label`, `red`, `green`)",
        ),
        (
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
             property list uchar float z\nproperty uint label\nend_header\n"
                .into(),
            None,
            "t.ply:6:27: field `z` must hold one value per point, but is a list",
        ),
        (
            format!("ply\nformat ascii 1.0\n{VERTEX_XYZL}property int x\nend_header\n"),
            None,
            "t.ply:8:14: field `x` is declared twice",
        ),
        (
            format!("ply\nformat ascii 1.0\n{VERTEX_XYZL}element face 1\nproperty list float int idx\nend_header\n"),
            None,
            "t.ply:9:15: field `idx` has type `float`, but must be an integer type for the list length (usually `uchar`)",
        ),
        (
            format!("ply\nformat ascii 1.0\nmaterial wood\n{VERTEX_XYZL}end_header\n"),
            None,
            "t.ply:3:1: unknown header keyword `material`",
        ),
        (
            "ply\nformat ascii 1.0\nelement vertex many\nend_header\n".into(),
            None,
            "t.ply:3:16: bad `element` value `many`: expected a whole number of elements",
        ),
    ];
    for (text, label_field, expected) in cases {
        assert_eq!(
            ply_error(text.as_bytes(), label_field),
            expected,
            "for\n{text}"
        );
    }
}

#[test]
fn ply_data_errors() {
    let ascii = |extra_header: &str, body: &str| {
        format!("ply\nformat ascii 1.0\n{VERTEX_XYZL}{extra_header}end_header\n{body}")
    };
    let faces = "element face 2\nproperty list char int vertex_indices\n";
    let cases = [
        (
            ascii("", "1 2 x 4\n"),
            "t.ply:9:5: `x` is not a valid 32-bit float",
        ),
        (
            ascii("", "1 2 3\n"),
            "t.ply:9:1: expected 4 values on this line, found 3",
        ),
        (
            ascii("", "1 2 3 4 5\n"),
            "t.ply:9:1: expected 4 values on this line, found 5",
        ),
        (
            ascii("", ""),
            "t.ply:9:1: expected 1 `vertex` lines, found 0",
        ),
        (
            ascii(faces, "1 2 3 4\n3 0 0 0\n"),
            "t.ply:13:1: expected 2 `face` lines, found 1",
        ),
        (
            ascii(faces, "1 2 3 4\n3 0 0 0\n-1\n"),
            "t.ply:13:1: list length `-1` is not a whole number of items",
        ),
        (
            ascii(faces, "1 2 3 4\n3 0 0 0\n2 0\n"),
            "t.ply:13:1: expected 3 values on this line, found 2",
        ),
        (
            ascii(
                "property float red\nproperty float green\nproperty float blue\n",
                "1 2 3 4 1 0.5 1.5\n",
            ),
            "t.ply:12:15: `blue` value `1.5` is not a colour",
        ),
        (
            ascii(
                "property int red\nproperty int green\nproperty int blue\n",
                "1 2 3 4 256 0 0\n",
            ),
            "t.ply:12:9: `red` value `256` is not a colour",
        ),
    ];
    for (text, expected) in cases {
        assert_eq!(ply_error(text.as_bytes(), None), expected, "for\n{text}");
    }

    let binary = write_ply(&sample_cloud(2, false), PlyFormat::BinaryLittleEndian);
    let header_len = binary.len() - 2 * 28;
    assert_eq!(
        ply_error(&binary[..binary.len() - 5], None),
        format!("t.ply (at byte {header_len}): truncated vertex data: expected 56 bytes, found 51")
    );
    let faces_first = faces_first_big_endian();
    // The first face's list claims 200 indices.
    let header_len = faces_first.len() - (13 + 17) - 2 * (24 + 16 + 2) - 2;
    let mut long_list = faces_first.clone();
    long_list[header_len] = 200;
    assert_eq!(
        ply_error(&long_list, Some("segment")),
        format!(
            "t.ply (at byte {}): truncated element data: expected 800 bytes, found {}",
            header_len + 1,
            faces_first.len() - header_len - 1
        )
    );
    let mut negative = faces_first.clone();
    let tags_at = faces_first.len() - 2;
    negative[tags_at..].copy_from_slice(&(-1i16).to_be_bytes());
    assert_eq!(
        ply_error(&negative, Some("segment")),
        format!(
            "t.ply (at vertex 1, property `tags`, byte {tags_at}): list length `-1` is not a whole number of items"
        )
    );
    let mut float_label = faces_first.clone();
    let label_at = header_len + 13 + 17 + 24;
    float_label[label_at..label_at + 4].copy_from_slice(&1.25f32.to_be_bytes());
    assert_eq!(
        ply_error(&float_label, Some("segment")),
        format!(
            "t.ply (at vertex 0, property `segment`, byte {label_at}): label `1.25` is not a whole number from 0 to 4294967295"
        )
    );
}

#[test]
fn label_names() {
    let names = LabelNames::from_path(&data("labels.json")).unwrap();
    assert_eq!(names.name(7), "apple");
    assert_eq!(names.name(0), "floor");
    assert_eq!(names.name(8), "label_8");
    assert_eq!(
        names.named().keys().copied().collect::<Vec<_>>(),
        vec![0, 7, 9]
    );
    let cloud = read_path(&data("mesh_with_faces.ply"), None).unwrap();
    names.check_segments(&cloud, "mesh.ply").unwrap();

    let file = data("labels.json").display().to_string();
    let extra = LabelNames::from_json_str(r#"{"7": "apple", "12": "cup"}"#, &file).unwrap();
    assert_eq!(
        extra
            .check_segments(&cloud, "mesh.ply")
            .unwrap_err()
            .one_line(),
        format!("{file}:1:16: label 12 (`cup`) has no points in `mesh.ply`")
    );
}

#[test]
fn label_name_errors() {
    let error = |json: &str| {
        LabelNames::from_json_str(json, "names.json")
            .unwrap_err()
            .one_line()
    };
    assert_eq!(
        error(r#"{"1": "apple", "one": "table"}"#),
        "names.json:1:16: key `one` is not a label number"
    );
    assert_eq!(
        error(r#"{"01": "apple"}"#),
        "names.json:1:2: key `01` is not a label number"
    );
    assert_eq!(
        error("{\n  \"1\": \"apple\",\n  \"-1\": \"pear\"\n}"),
        "names.json:3:3: key `-1` is not a label number"
    );
    assert_eq!(
        error("{\n  \"1\": \"apple\",\n  \"2\":   3\n}"),
        "names.json:3:10: label `2` must be named by a non-empty string, found a number"
    );
    assert_eq!(
        error(r#"{"1": ""}"#),
        "names.json:1:7: label `1` must be named by a non-empty string, found an empty string"
    );
    assert_eq!(
        error("{\n  \"1\": \"apple\",\n  \"1\": \"pear\"\n}"),
        "names.json:3:3: label `1` is named twice (first at line 2, column 3)"
    );
    // Columns count characters, as editors do: `é` is two bytes.
    assert_eq!(
        error("{\"1\": \"café\", \"2\": \"café\"}"),
        "names.json:1:15: labels 1 and 2 are both named `café` (label 1 at line 1, column 2)"
    );
    assert_eq!(
        error("{\n  \"1\": \"apple\",\n}"),
        "names.json:2:15: bad label-name file: trailing commas are not allowed"
    );
    assert_eq!(
        error("\n\n   "),
        "names.json:3:4: bad label-name file: the file holds no JSON value"
    );
    assert_eq!(
        error(r#"  ["apple"]"#),
        "names.json:1:3: bad label-name file: expected an object mapping label numbers to names, found an array"
    );
}

// ---- mutation: truncated and damaged files give errors, never panics ----

/// Valid files of every encoding, each with the reader that reads it.
fn valid_files() -> Vec<(String, Vec<u8>, bool)> {
    let cloud = sample_cloud(12, true);
    let plain = sample_cloud(12, false);
    let mut files = Vec::new();
    for encoding in PCD_ENCODINGS {
        files.push((
            format!("{encoding:?}.pcd"),
            write_pcd(&cloud, encoding),
            true,
        ));
        files.push((
            format!("{encoding:?}-plain.pcd"),
            write_pcd(&plain, encoding),
            true,
        ));
    }
    for format in PLY_FORMATS {
        files.push((format!("{format:?}.ply"), write_ply(&cloud, format), false));
    }
    files.push(("padded-binary.pcd".into(), padded_binary(), true));
    files.push(("padded-compressed.pcd".into(), padded_compressed(), true));
    files.push((
        "pcl.pcd".into(),
        std::fs::read(data("pcl_xyzrgbnormal_label.pcd")).unwrap(),
        true,
    ));
    files.push((
        "faces.ply".into(),
        std::fs::read(data("mesh_with_faces.ply")).unwrap(),
        false,
    ));
    files.push(("faces-first.ply".into(), faces_first_big_endian(), false));
    files
}

/// Reads `bytes`, turning a panic into a test failure that names the input.
fn read_without_panic(bytes: &[u8], is_pcd: bool, what: &str) -> Result<LabelledCloud, CloudError> {
    let label_field = if what.starts_with("faces-first") {
        Some("segment")
    } else {
        None
    };
    std::panic::catch_unwind(|| {
        if is_pcd {
            read_pcd(bytes, "m", label_field)
        } else {
            read_ply(bytes, "m", label_field)
        }
    })
    .unwrap_or_else(|_| panic!("reader panicked on {what}"))
}

#[test]
fn every_truncation_is_handled() {
    for (name, bytes, is_pcd) in valid_files() {
        let full = read_without_panic(&bytes, is_pcd, &name);
        // The only warning a valid file may give: labels carried by NaN points alone (PCL's
        // organized clouds label missing depth too).
        let only_nan_labels = |c: &LabelledCloud| {
            c.warnings
                .iter()
                .all(|w| matches!(w, CloudWarning::OnlyNonFinite { .. }))
        };
        assert!(full.as_ref().is_ok_and(only_nan_labels), "{name}: {full:?}");
        let is_binary =
            !name.contains("Ascii") && !name.ends_with("pcl.pcd") && name != "faces.ply";
        for len in 0..bytes.len() {
            let result =
                read_without_panic(&bytes[..len], is_pcd, &format!("{name} cut to {len} bytes"));
            if is_binary {
                assert!(result.is_err(), "{name} cut to {len} bytes was accepted");
            }
        }
    }
}

#[test]
fn seeded_byte_mutations_are_handled() {
    let mut rng = SplitMix(0x5ecc);
    let files = valid_files();
    let (mut rejected, mut warned) = (0, 0);
    let mut total = 0;
    for round in 0..20_000 {
        let (name, original, is_pcd) = &files[round % files.len()];
        let mut bytes = original.clone();
        for _ in 0..1 + rng.below(3) {
            let at = rng.below(bytes.len());
            match rng.below(3) {
                0 => bytes[at] ^= 1 << rng.below(8),
                1 => bytes.insert(at, rng.next() as u8),
                _ => {
                    bytes.remove(at);
                }
            }
        }
        total += 1;
        match read_without_panic(&bytes, *is_pcd, &format!("{name}, mutation round {round}")) {
            Err(_) => rejected += 1,
            Ok(cloud) if !cloud.warnings.is_empty() => warned += 1,
            Ok(_) => {}
        }
    }
    // Most damage must be noticed, as an error or (a byte inserted into binary data makes it
    // longer than declared, which PCL tolerates) a warning; a flipped bit in a coordinate is
    // legitimately a valid file.
    assert!(
        (rejected + warned) * 2 > total,
        "only {rejected} of {total} mutated files were rejected and {warned} warned about"
    );
}

/// The header ends at `DATA ...\n` (PCD) or `end_header\n` (PLY).
fn header_len(bytes: &[u8]) -> usize {
    let text = String::from_utf8_lossy(bytes);
    [
        "\nend_header\n",
        "\nDATA ascii\n",
        "\nDATA binary\n",
        "\nDATA binary_compressed\n",
    ]
    .iter()
    .find_map(|end| text.find(end).map(|at| at + end.len()))
    .unwrap()
}

#[test]
fn extreme_header_numbers_are_handled() {
    let extremes = [
        "0",
        "1",
        "4294967295",
        "4294967296",
        "18446744073709551615",
        "99999999999999999999",
    ];
    for (name, bytes, is_pcd) in valid_files() {
        let end = header_len(&bytes);
        let header = String::from_utf8(bytes[..end].to_vec()).unwrap();
        let body = &bytes[end..];
        let words: Vec<&str> = header.split(' ').collect();
        for (i, word) in words.iter().enumerate() {
            let digits = word.trim_end_matches('\n');
            if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
                continue;
            }
            for extreme in extremes {
                let mut changed = words.clone();
                let replaced = word.replacen(digits, extreme, 1);
                changed[i] = &replaced;
                let mut mutated = changed.join(" ").into_bytes();
                mutated.extend(body);
                let what = format!("{name} with header word {i} set to {extreme}");
                let _ = read_without_panic(&mutated, is_pcd, &what);
            }
        }
    }
}

#[cfg(feature = "compiler")]
#[test]
fn errors_carry_codes_and_help() {
    use miette::Diagnostic;
    let missing = read_pcd(
        b"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 0\nDATA ascii\n",
        "t.pcd",
        None,
    )
    .unwrap_err();
    assert_eq!(
        missing.code().unwrap().to_string(),
        "cloud_missing_label_field"
    );
    let help = missing.help().unwrap().to_string();
    for way in [
        "`--label-field`",
        "`--segment`",
        "`secc segment CLOUD -o OUT.pcd`",
    ] {
        assert!(help.contains(way), "{help}");
    }
    let json = LabelNames::from_json_str("[", "n.json").unwrap_err();
    assert_eq!(
        json.help().unwrap().to_string(),
        r#"a label-name file is one JSON object mapping label numbers to names, like `{"1": "apple", "2": "table"}`"#
    );
    let malformed = read_pcd(format!("{XYZL}DATA\n").as_bytes(), "t.pcd", None).unwrap_err();
    assert_eq!(
        malformed.help().unwrap().to_string(),
        "write the line in the form `DATA ascii|binary|binary_compressed`"
    );
}

#[test]
fn a_cloud_declaring_more_points_than_secc_reads_is_refused_before_it_is_read() {
    // 60 million points in a few bytes: refused from the header, nothing allocated for them.
    let n = secc::cloud::MAX_POINTS + 1;
    let pcd = xyzl_with("WIDTH", &format!("WIDTH {n}")).replace("POINTS 2", &format!("POINTS {n}"))
        + "DATA binary_compressed\n";
    assert_eq!(
        pcd_error(pcd.as_bytes()),
        format!("t.pcd:9:1: the cloud declares {n} points, more than secc reads (50000000)")
    );
    let ply = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {n}\nproperty float x\n\
         property float y\nproperty float z\nproperty uint label\nend_header\n"
    );
    let err = ply_error(ply.as_bytes(), None);
    assert!(err.contains("more than secc reads (50000000)"), "{err}");
}

#[test]
fn a_label_whose_every_point_is_nan_is_named_in_a_warning() {
    let pcd = xyzl_with("WIDTH", "WIDTH 4").replace("POINTS 2", "POINTS 4")
        + "DATA ascii\nnan 0 0 1\n0 nan 0 1\n0 0 0 2\n0.1 0 0 2\n";
    let cloud = read_pcd(pcd.as_bytes(), "t.pcd", None).expect("a readable cloud");
    assert_eq!(cloud.skipped_non_finite, 2);
    let warnings: Vec<String> = cloud.warnings.iter().map(|w| w.to_string()).collect();
    assert_eq!(
        warnings,
        [
            "`t.pcd`: every point of label(s) 1 has a NaN or infinite coordinate: no object is made for them"
        ]
    );
    // A label with some finite points is kept without a word.
    let pcd = xyzl_with("WIDTH", "WIDTH 3").replace("POINTS 2", "POINTS 3")
        + "DATA ascii\nnan 0 0 2\n0 0 0 2\n0.1 0 0 2\n";
    let cloud = read_pcd(pcd.as_bytes(), "t.pcd", None).expect("a readable cloud");
    assert!(cloud.warnings.is_empty());
}
