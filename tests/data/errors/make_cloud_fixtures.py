#!/usr/bin/env python3
"""Writes the fixtures of the cloud_* and bag_* codes into this folder: for each code, the
arguments of one `secc` run that fails with it (`<code>.args`) and the inputs it names
(`<code>.pcd`, `.ply`, `.json`, `.mcap`). Pure Python, no dependencies: the bags are minimal
MCAP files (header, schema, channel, messages, data end, footer; no chunks, no index), their
messages PointCloud2 in CDR as tests/bags.rs writes them. Run it from anywhere; it rewrites
only the files it names."""

import struct
from pathlib import Path

HERE = Path(__file__).resolve().parent

XYZL = ("VERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
        "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\n")
ASCII_POINTS = "DATA ascii\n0 0 0 1\n0.1 0 0 2\n"


def xyzl_with(key, line):
    return "".join((line if l.split(" ")[0] == key else l) + "\n" for l in XYZL.splitlines())


VERTEX = ("element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
          "property uint label\n")


def ply(header, body):
    return f"ply\nformat ascii 1.0\n{header}end_header\n{body}"


def write(name, data):
    path = HERE / name
    path.write_bytes(data if isinstance(data, bytes) else data.encode())


def args(code, *argv):
    write(f"{code}.args", "\n".join(argv) + "\n")


def pcd(code, text, *extra):
    write(f"{code}.pcd", text)
    args(code, "graph", f"{code}.pcd", *extra)


def cloud_fixtures():
    args("cloud_io", "graph", "cloud_io.pcd")  # no such file
    pcd("cloud_not_text", b"VERSION 0.7\nFIELDS x y \xff z\nDATA ascii\n")
    pcd("cloud_malformed_header",
        xyzl_with("VIEWPOINT", "VIEWPOINT 0 0 0 1 0 0") + ASCII_POINTS)
    pcd("cloud_unknown_header_key", XYZL + "COLOR red\n" + ASCII_POINTS)
    pcd("cloud_duplicate_header_key", XYZL + "WIDTH 2\n" + ASCII_POINTS)
    pcd("cloud_missing_header_key", XYZL)
    pcd("cloud_bad_header_value", xyzl_with("WIDTH", "WIDTH two") + ASCII_POINTS)
    pcd("cloud_unknown_data_kind", XYZL + "DATA zip\n")
    pcd("cloud_unknown_field_type", xyzl_with("TYPE", "TYPE F F X U") + ASCII_POINTS)
    pcd("cloud_field_list_length", xyzl_with("SIZE", "SIZE 4 4 4") + ASCII_POINTS)
    pcd("cloud_too_many_points",
        xyzl_with("WIDTH", "WIDTH 60000000").replace("POINTS 2", "POINTS 60000000")
        + "DATA ascii\n")
    pcd("cloud_point_count_mismatch", xyzl_with("POINTS", "POINTS 3") + ASCII_POINTS)
    pcd("cloud_missing_coordinate", xyzl_with("FIELDS", "FIELDS a y z label") + ASCII_POINTS)
    pcd("cloud_missing_label_field",
        xyzl_with("FIELDS", "FIELDS x y z intensity") + ASCII_POINTS)
    pcd("cloud_duplicate_field", xyzl_with("FIELDS", "FIELDS x y x label") + ASCII_POINTS)
    pcd("cloud_field_not_scalar", xyzl_with("COUNT", "COUNT 1 3 1 1") + ASCII_POINTS)
    pcd("cloud_bad_field_type",
        "FIELDS x y z label rgb\nSIZE 4 4 4 4 1\nTYPE F F F U U\nWIDTH 1\nDATA ascii\n0 0 0 1 0\n")
    # Binary: two points of 16 bytes declared, 31 bytes given.
    binary = (XYZL + "DATA binary\n").encode() + struct.pack("<3fI", 0, 0, 0, 1) + bytes(15)
    pcd("cloud_truncated", binary)
    # binary_compressed: the block says it decodes to 31 bytes, the header needs 32.
    compressed = (XYZL + "DATA binary_compressed\n").encode() + struct.pack("<II", 10, 31)
    pcd("cloud_bad_lzf", compressed + bytes(10))
    pcd("cloud_bad_number", XYZL + "DATA ascii\n0.1 0.2 abc 1\n1 1 1 1\n")
    pcd("cloud_token_count", XYZL + "DATA ascii\n1 2 3 4\n1 2 3\n")
    pcd("cloud_row_count", XYZL + "DATA ascii\n1 2 3 4\n")
    pcd("cloud_bad_label",
        xyzl_with("TYPE", "TYPE F F F F") + "DATA ascii\n1 2 3 4\n1 2 3 2.5\n")

    def ply_fixture(code, text):
        write(f"{code}.ply", text)
        args(code, "graph", f"{code}.ply")

    ply_fixture("cloud_unknown_property_type",
                ply(VERTEX.replace("property float z", "property flt z"), "1 2 3 4\n"))
    ply_fixture("cloud_missing_color_channel",
                ply(VERTEX + "property uchar red\nproperty uchar green\n", "1 2 3 4 0 0\n"))
    ply_fixture("cloud_bad_color",
                ply(VERTEX + "property int red\nproperty int green\nproperty int blue\n",
                    "1 2 3 4 256 0 0\n"))
    ply_fixture("cloud_bad_list_length",
                ply(VERTEX + "element face 1\nproperty list char int vertex_indices\n",
                    "1 2 3 4\n-1\n"))
    ply_fixture("cloud_not_ply", "plyx\nformat ascii 1.0\nend_header\n")
    ply_fixture("cloud_unsupported_ply_format",
                "ply\nformat ascii 2.0\n" + VERTEX + "end_header\n1 2 3 4\n")

    def labels(code, json):
        write(f"{code}.pcd", XYZL + ASCII_POINTS)
        write(f"{code}.json", json)
        args(code, "graph", f"{code}.pcd", "--labels", f"{code}.json")

    labels("cloud_labels_json", '{\n  "1": "cup",\n}\n')
    labels("cloud_bad_label_key", '{\n  "1": "cup",\n  "one": "table"\n}\n')
    labels("cloud_bad_label_name", '{\n  "1": "cup",\n  "2": 3\n}\n')
    labels("cloud_duplicate_label_key", '{\n  "1": "cup",\n  "1": "mug"\n}\n')
    labels("cloud_duplicate_label_name", '{\n  "1": "cup",\n  "2": "cup"\n}\n')
    labels("cloud_empty_segment", '{\n  "1": "cup",\n  "7": "table"\n}\n')


# ---- MCAP ----

MAGIC = b"\x89MCAP0\r\n"


def string(s):
    b = s.encode()
    return struct.pack("<I", len(b)) + b


def record(op, content):
    return struct.pack("<BQ", op, len(content)) + content


def mcap(channels, messages):
    """`channels`: (id, topic, schema name); `messages`: (channel id, log time ns, data)."""
    out = MAGIC + record(0x01, string("ros2") + string("secc fixtures"))
    for cid, topic, schema in channels:
        out += record(0x03, struct.pack("<H", cid) + string(schema) + string("ros2msg")
                      + struct.pack("<I", 0))
        out += record(0x04, struct.pack("<HH", cid, cid) + string(topic) + string("cdr")
                      + struct.pack("<I", 0))
    for seq, (cid, time, data) in enumerate(messages):
        out += record(0x05, struct.pack("<HIQQ", cid, seq, time, time) + data)
    out += record(0x0F, struct.pack("<I", 0))
    out += record(0x02, struct.pack("<QQI", 0, 0, 0))
    return out + MAGIC


POINTCLOUD2 = "sensor_msgs/msg/PointCloud2"
TWO_FIELDS = [("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("label", 16, 6)]


def two_points_data():
    data = b""
    for p, label in (((1.0, 2.0, 3.0), 5), ((-0.5, 0.25, 8.0), 6)):
        data += struct.pack("<3f", *p) + b"\xaa" * 4 + struct.pack("<I", label)
    return data


def cdr(encapsulation=1, frame_id=b"map", height=1, width=2, fields=TWO_FIELDS,
        point_step=20, row_step=40, data=None):
    """A PointCloud2 in CDR, little-endian data (tests/bags.rs `Msg::cdr`)."""
    data = two_points_data() if data is None else data
    big = encapsulation == 0
    end = ">" if big else "<"
    m = bytearray(struct.pack(">H", encapsulation) + b"\0\0")

    def u32(v):
        while (len(m) - 4) % 4:
            m.append(0)
        m.extend(struct.pack(end + "I", v))

    def seq(b):
        u32(len(b))
        m.extend(b)

    u32(7)
    u32(9)
    seq(frame_id + b"\0")
    u32(height)
    u32(width)
    u32(len(fields))
    for name, offset, datatype in fields:
        seq(name.encode() + b"\0")
        u32(offset)
        m.append(datatype)
        u32(1)
    m.append(0)  # little-endian data
    u32(point_step)
    u32(row_step)
    seq(data)
    m.append(0)  # is_dense
    return bytes(m)


def bag(code, data, *extra):
    write(f"{code}.mcap", data)
    args(code, "graph", f"{code}.mcap", *extra)


def one_cloud(**message):
    return mcap([(1, "/points", POINTCLOUD2)], [(1, 0, cdr(**message))])


def bag_fixtures():
    args("bag_io", "graph", "bag_io.mcap")  # no such file
    bag("bag_not_mcap", "# .PCD v0.7: not a bag\n")
    bag("bag_damaged", one_cloud()[:60])
    good = one_cloud()
    bag("bag_no_such_topic", good, "--topic", "/pionts")
    chatter = mcap([(1, "/points", POINTCLOUD2), (2, "/chatter", "std_msgs/msg/String")],
                   [(1, 0, cdr()), (2, 1, b"\0\1\0\0\3\0\0\0hi\0")])
    bag("bag_not_point_cloud2", chatter, "--topic", "/chatter")
    bag("bag_no_cloud_topic",
        mcap([(2, "/chatter", "std_msgs/msg/String")], [(2, 0, b"\0\1\0\0\3\0\0\0hi\0")]))
    bag("bag_which_topic",
        mcap([(1, "/points", POINTCLOUD2), (2, "/more_points", POINTCLOUD2)],
             [(1, 0, cdr()), (2, 1, cdr())]))
    bag("bag_frame_out_of_range", good, "--frame", "3")
    bag("bag_at_past_end",
        mcap([(1, "/points", POINTCLOUD2)], [(1, 0, cdr()), (1, 1_000_000_000, cdr())]),
        "--at", "5")
    bag("bag_encapsulation", one_cloud(encapsulation=2))
    bag("bag_truncated", one_cloud(data=two_points_data()[:10]))
    bag("bag_not_text", one_cloud(frame_id=b"\xff\xfe"))
    bag("bag_no_xyz", one_cloud(fields=TWO_FIELDS[:2]))
    bag("bag_unsupported_datatype", one_cloud(fields=[("x", 0, 3), ("y", 4, 7), ("z", 8, 7)]))
    bag("bag_bad_layout", one_cloud(fields=[("x", 0, 7), ("y", 4, 7), ("z", 18, 7)]))
    bag("bag_too_many_points", one_cloud(height=100_000, width=100_000))
    bag("bag_no_label_field", one_cloud(fields=TWO_FIELDS[:3]))


if __name__ == "__main__":
    cloud_fixtures()
    bag_fixtures()
