//! ROS 2 bags (rosbag2's MCAP storage): the `sensor_msgs/msg/PointCloud2` messages of a topic
//! as [`LabelledCloud`]s.
//!
//! The MCAP container (records, chunks, zstd/lz4 compression) is read by the `mcap` crate;
//! the messages' CDR by [`super::cdr`]. Frames of a topic are numbered from 0 in the order the
//! bag stores them (rosbag2 stores messages as they arrive); times are log times, in seconds
//! from the bag's first message, as `ros2 bag info` and `ros2 bag play --start-offset` count.

use std::fmt;
use std::path::Path;

use secc_model::loc::{Loc, Located};

use super::cdr;
use super::{LabelledCloud, ReadOptions};

/// The schema name of the one message type read.
pub const POINT_CLOUD2: &str = "sensor_msgs/msg/PointCloud2";

/// The 8 bytes every MCAP file starts with.
const MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// Which message of a topic to read.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Frame {
    /// The `n`th, counted from 0 in stored order (`Index(0)`, the first, is the default).
    Index(usize),
    /// The first logged at or after this many seconds from the bag's first message.
    At(f64),
}

impl Default for Frame {
    fn default() -> Self {
        Frame::Index(0)
    }
}

/// Where a message is: the bag, the topic, and the message's index on that topic.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MessageAt {
    /// The bag file.
    pub file: String,
    /// The topic.
    pub topic: String,
    /// The message's index on the topic, from 0.
    pub index: usize,
}

impl MessageAt {
    /// The message as a place: the bag, with the message as the path (`#3 on /points`).
    pub fn loc(&self) -> Loc {
        Loc::file(&self.file).with_path(self.path())
    }

    /// Byte `offset` of the message as a place (`#3 on /points, byte 36`).
    pub fn byte(&self, offset: usize) -> Loc {
        Loc::file(&self.file).with_path(format!("{}, byte {offset}", self.path()))
    }

    fn path(&self) -> String {
        format!("#{} on {}", self.index, self.topic)
    }
}

impl fmt::Display for MessageAt {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "`{}`: topic `{}`, message {}",
            self.file, self.topic, self.index
        )
    }
}

/// A topic of a bag, as `--list-topics` shows it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Topic {
    /// The topic's name.
    pub name: String,
    /// Its message type (the schema name, `sensor_msgs/msg/PointCloud2`).
    pub schema: String,
    /// The message encoding (`cdr` for ROS 2).
    pub encoding: String,
    /// The log time of each of its messages, in stored order, in nanoseconds.
    pub times: Vec<u64>,
}

impl Topic {
    /// Whether its messages are PointCloud2 in CDR: the topics secc reads.
    pub fn is_cloud(&self) -> bool {
        self.schema == POINT_CLOUD2 && self.encoding == "cdr"
    }
}

/// A PointCloud2 message read from a bag: the cloud and where and when it was.
#[derive(Clone, Debug, PartialEq)]
pub struct BagCloud {
    /// The topic, and the message's index on it.
    pub at: MessageAt,
    /// Its log time, in seconds from the bag's first message.
    pub seconds: f64,
    /// Its `header.stamp` (seconds, nanoseconds).
    pub stamp: (i32, u32),
    /// Its `header.frame_id`.
    pub frame_id: String,
    /// Its points; labelled when the message has the label field.
    pub cloud: LabelledCloud,
}

/// A bag read into memory, with its topics.
#[derive(Debug)]
pub struct Bag {
    file: String,
    bytes: Vec<u8>,
    topics: Vec<Topic>,
    start: u64,
}

impl Bag {
    /// Reads the bag at `path` (at most [`secc_model::limits::CLOUD`] bytes), refusing a file that
    /// does not start like MCAP before reading it all.
    pub fn open(path: &Path) -> Result<Bag, BagError> {
        let file = path.display().to_string();
        let bytes = secc_model::limits::read_checked(path, secc_model::limits::CLOUD, |start| {
            if start.len() >= MAGIC.len() && !start.starts_with(MAGIC) {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    "it does not start with the MCAP magic bytes `\\x89MCAP0\\r\\n`",
                ));
            }
            Ok(())
        })
        .map_err(|source| {
            let kind = match source.kind() {
                std::io::ErrorKind::InvalidData => BagErrorKind::NotMcap {
                    reason: source.to_string(),
                },
                _ => BagErrorKind::Io { source },
            };
            BagError::new(kind, Loc::file(&file))
        })?;
        Bag::from_bytes(bytes, &file)
    }

    /// A bag from its bytes; `file` names it in errors. Scans it once for its topics.
    pub fn from_bytes(bytes: Vec<u8>, file: &str) -> Result<Bag, BagError> {
        if !bytes.starts_with(MAGIC) {
            let kind = BagErrorKind::NotMcap {
                reason: "it does not start with the MCAP magic bytes `\\x89MCAP0\\r\\n`".to_owned(),
            };
            return Err(BagError::new(kind, Loc::file(file)));
        }
        let mut bag = Bag {
            file: file.to_owned(),
            bytes,
            topics: Vec::new(),
            start: u64::MAX,
        };
        let mut topics: Vec<Topic> = Vec::new();
        let mut start = u64::MAX;
        for message in bag.messages()? {
            let message = message?;
            start = start.min(message.log_time);
            let name = &message.channel.topic;
            let i = match topics.iter().position(|t| &t.name == name) {
                Some(i) => i,
                None => {
                    topics.push(Topic {
                        name: name.clone(),
                        schema: message
                            .channel
                            .schema
                            .as_ref()
                            .map_or_else(String::new, |s| s.name.clone()),
                        encoding: message.channel.message_encoding.clone(),
                        times: Vec::new(),
                    });
                    topics.len() - 1
                }
            };
            topics[i].times.push(message.log_time);
        }
        topics.sort_by(|a, b| a.name.cmp(&b.name));
        bag.topics = topics;
        bag.start = start;
        Ok(bag)
    }

    /// The bag's topics that have messages, by name.
    pub fn topics(&self) -> &[Topic] {
        &self.topics
    }

    /// The bag's file name, as errors give it.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// The topic to read: `wanted`, checked to exist and to carry PointCloud2; without one,
    /// the bag's only PointCloud2 topic.
    pub fn cloud_topic(&self, wanted: Option<&str>) -> Result<&Topic, BagError> {
        let clouds: Vec<&str> = self
            .topics
            .iter()
            .filter(|t| t.is_cloud())
            .map(|t| t.name.as_str())
            .collect();
        let Some(wanted) = wanted else {
            return match clouds.as_slice() {
                [one] => self.cloud_topic(Some(one)),
                [] => Err(self.error(BagErrorKind::NoCloudTopic {
                    topics: list(self.topics.iter().map(|t| t.name.as_str())),
                })),
                _ => Err(self.error(BagErrorKind::WhichTopic {
                    topics: list(clouds.iter().copied()),
                })),
            };
        };
        let Some(topic) = self.topics.iter().find(|t| t.name == wanted) else {
            return Err(self.error(BagErrorKind::NoSuchTopic {
                topic: wanted.to_owned(),
                hint: did_you_mean(wanted, &clouds),
            }));
        };
        if !topic.is_cloud() {
            return Err(self.error(BagErrorKind::NotPointCloud2 {
                topic: wanted.to_owned(),
                schema: format!("{} ({})", topic.schema, topic.encoding),
                hint: did_you_mean(wanted, &clouds),
            }));
        }
        Ok(topic)
    }

    /// The index on `topic` of the message `frame` selects.
    pub fn frame_index(&self, topic: &Topic, frame: Frame) -> Result<usize, BagError> {
        let count = topic.times.len();
        match frame {
            Frame::Index(index) => {
                if index < count {
                    Ok(index)
                } else {
                    Err(self.error(BagErrorKind::FrameOutOfRange {
                        topic: topic.name.clone(),
                        frame: index,
                        count,
                    }))
                }
            }
            Frame::At(seconds) => topic
                .times
                .iter()
                .position(|&t| self.seconds(t) >= seconds)
                .ok_or_else(|| {
                    self.error(BagErrorKind::AtPastEnd {
                        topic: topic.name.clone(),
                        at: seconds,
                        last: topic
                            .times
                            .iter()
                            .map(|&t| self.seconds(t))
                            .fold(0.0, f64::max),
                    })
                }),
        }
    }

    /// A log time in seconds from the bag's first message.
    fn seconds(&self, log_time: u64) -> f64 {
        log_time.saturating_sub(self.start) as f64 / 1e9
    }

    /// Reads the message `frame` selects of `topic` (see [`Bag::cloud_topic`]).
    pub fn read(
        &self,
        topic: Option<&str>,
        frame: Frame,
        options: &ReadOptions,
    ) -> Result<BagCloud, BagError> {
        let topic = self.cloud_topic(topic)?;
        let index = self.frame_index(topic, frame)?;
        match self.frames(Some(&topic.name), options)?.nth(index) {
            Some(read) => read,
            // The scan counted it: only a bag that changed under us gets here.
            None => Err(self.error(BagErrorKind::FrameOutOfRange {
                topic: topic.name.clone(),
                frame: index,
                count: topic.times.len(),
            })),
        }
    }

    /// Every message of `topic` (see [`Bag::cloud_topic`]) in stored order, decoded one at a
    /// time as the iterator is advanced.
    pub fn frames<'b>(
        &'b self,
        topic: Option<&str>,
        options: &ReadOptions<'b>,
    ) -> Result<Frames<'b>, BagError> {
        let topic = self.cloud_topic(topic)?.name.clone();
        Ok(Frames {
            bag: self,
            messages: self.messages()?,
            topic,
            index: 0,
            options: *options,
        })
    }

    fn messages(&self) -> Result<Messages<'_>, BagError> {
        let stream = mcap::MessageStream::new(&self.bytes).map_err(|e| self.damaged(&e))?;
        Ok(Messages {
            bag: self,
            stream: Some(stream),
        })
    }

    fn damaged(&self, error: &mcap::McapError) -> BagError {
        let reason = error.to_string();
        self.error(match error {
            mcap::McapError::BadMagic => BagErrorKind::NotMcap { reason },
            _ => BagErrorKind::Damaged { reason },
        })
    }

    /// `kind` at the bag as a whole (its topics, its container).
    fn error(&self, kind: BagErrorKind) -> BagError {
        BagError::new(kind, Loc::file(&self.file))
    }
}

/// The bag's messages, with the crate's errors made [`BagError`]s; the first error ends it
/// (the crate's stream may repeat one).
struct Messages<'b> {
    bag: &'b Bag,
    stream: Option<mcap::MessageStream<'b>>,
}

impl Iterator for Messages<'_> {
    type Item = Result<mcap::Message<'static>, BagError>;

    fn next(&mut self) -> Option<Self::Item> {
        let item = self.stream.as_mut()?.next()?;
        Some(item.map_err(|e| {
            self.stream = None;
            self.bag.damaged(&e)
        }))
    }
}

/// The PointCloud2 messages of one topic, decoded one by one ([`Bag::frames`]).
pub struct Frames<'b> {
    bag: &'b Bag,
    messages: Messages<'b>,
    topic: String,
    index: usize,
    options: ReadOptions<'b>,
}

impl Frames<'_> {
    /// The next message of the topic, skipped over without decoding.
    fn next_message(&mut self) -> Option<Result<(MessageAt, mcap::Message<'static>), BagError>> {
        loop {
            let message = match self.messages.next()? {
                Ok(m) => m,
                Err(e) => return Some(Err(e)),
            };
            if message.channel.topic == self.topic {
                let at = MessageAt {
                    file: self.bag.file.clone(),
                    topic: self.topic.clone(),
                    index: self.index,
                };
                self.index += 1;
                return Some(Ok((at, message)));
            }
        }
    }
}

impl Iterator for Frames<'_> {
    type Item = Result<BagCloud, BagError>;

    fn next(&mut self) -> Option<Self::Item> {
        Some(self.next_message()?.and_then(|(at, message)| {
            let decoded = cdr::decode_point_cloud2(&message.data, &at)?;
            let cloud = cdr::to_cloud(&decoded, &self.options, &at)?;
            Ok(BagCloud {
                seconds: self.bag.seconds(message.log_time),
                stamp: decoded.stamp,
                frame_id: decoded.frame_id,
                at,
                cloud,
            })
        }))
    }

    /// Skips messages without decoding them (`--frame N` decodes one).
    fn nth(&mut self, n: usize) -> Option<Self::Item> {
        for _ in 0..n {
            if let Err(e) = self.next_message()? {
                return Some(Err(e));
            }
        }
        self.next()
    }
}

/// `a`, `b`, `c` as "`a`, `b`, `c`", or "none".
fn list<'a>(names: impl Iterator<Item = &'a str>) -> String {
    let names: Vec<String> = names.map(|n| format!("`{n}`")).collect();
    if names.is_empty() {
        "none".to_owned()
    } else {
        names.join(", ")
    }
}

/// `did you mean `x`?` (the closest PointCloud2 topic), or the list of them.
fn did_you_mean(word: &str, topics: &[&str]) -> String {
    secc_model::suggest::help_or(word, topics.iter().copied(), || {
        format!(
            "the PointCloud2 topics are: {} (`--list-topics` lists every topic)",
            list(topics.iter().copied())
        )
    })
}

/// Why a bag, or a PointCloud2 message in it, could not be read: a cause ([`BagErrorKind`]) at
/// a place (the bag, or a message of it: `#3 on /points`).
pub type BagError = Located<BagErrorKind>;

/// What can be wrong with a bag or a PointCloud2 message in it: one variant a cause.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum BagErrorKind {
    /// The file could not be read from disk.
    #[error("cannot read the bag: {source}")]
    #[diagnostic(code(bag_io), help("{}", secc_model::limits::hint(.source)))]
    Io {
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },

    /// The file is not MCAP.
    #[error("not an MCAP file: {reason}")]
    #[diagnostic(
        code(bag_not_mcap),
        help(
            "secc reads ROS 2 bags in rosbag2's MCAP storage (`ros2 bag record -s mcap`); \
             convert a sqlite3 bag with `ros2 bag convert`"
        )
    )]
    NotMcap {
        /// What is wrong.
        reason: String,
    },

    /// The MCAP container is damaged (a record or chunk cut off or inconsistent).
    #[error("damaged MCAP: {reason}")]
    #[diagnostic(
        code(bag_damaged),
        help(
            "the bag may be cut off (a recording that was killed): `mcap recover` can \
             often rebuild it"
        )
    )]
    Damaged {
        /// The MCAP reader's error.
        reason: String,
    },

    /// `--topic` names no topic of the bag.
    #[error("the bag has no topic `{topic}`")]
    #[diagnostic(code(bag_no_such_topic), help("{hint}"))]
    NoSuchTopic {
        /// The topic asked for.
        topic: String,
        /// The closest PointCloud2 topic, or the list of them.
        hint: String,
    },

    /// `--topic` names a topic of another message type.
    #[error("topic `{topic}` carries {schema}, not sensor_msgs/msg/PointCloud2 (cdr)")]
    #[diagnostic(code(bag_not_point_cloud2), help("{hint}"))]
    NotPointCloud2 {
        /// The topic.
        topic: String,
        /// Its message type and encoding.
        schema: String,
        /// The PointCloud2 topics there are.
        hint: String,
    },

    /// No `--topic`, and the bag has no PointCloud2 topic.
    #[error("the bag has no sensor_msgs/msg/PointCloud2 topic (its topics: {topics})")]
    #[diagnostic(
        code(bag_no_cloud_topic),
        help("record the point-cloud topic, e.g. `ros2 bag record /camera/depth/points`")
    )]
    NoCloudTopic {
        /// Every topic it has.
        topics: String,
    },

    /// No `--topic`, and the bag has several PointCloud2 topics.
    #[error("the bag has several PointCloud2 topics: {topics}")]
    #[diagnostic(code(bag_which_topic), help("choose one with `--topic`"))]
    WhichTopic {
        /// The PointCloud2 topics.
        topics: String,
    },

    /// `--frame` is past the last message of the topic.
    #[error("topic `{topic}` has {count} message(s), so there is no frame {frame}")]
    #[diagnostic(
        code(bag_frame_out_of_range),
        help("frames are counted from 0: give `--frame` less than {count}")
    )]
    FrameOutOfRange {
        /// The topic.
        topic: String,
        /// The frame asked for.
        frame: usize,
        /// How many messages the topic has.
        count: usize,
    },

    /// `--at` is after the topic's last message.
    #[error("topic `{topic}` has no message at or after {at} s")]
    #[diagnostic(
        code(bag_at_past_end),
        help(
            "its last message is at {last:.3} s from the bag's start: give `--at` no later \
             than that"
        )
    )]
    AtPastEnd {
        /// The topic.
        topic: String,
        /// The time asked for, in seconds from the bag's start.
        at: f64,
        /// The topic's last message, in seconds from the bag's start.
        last: f64,
    },

    /// The message's encapsulation is not plain CDR.
    #[error("encapsulation {id:#06x} is not plain CDR")]
    #[diagnostic(
        code(bag_encapsulation),
        help(
            "secc reads CDR_BE (0x0000) and CDR_LE (0x0001), what ROS 2 publishes; \
             parameter-list and XCDR2 encodings are not read"
        )
    )]
    Encapsulation {
        /// The representation id.
        id: u16,
    },

    /// The message ends before a member, or a length in it runs past its end (placed at the
    /// member's byte of the message).
    #[error("`{field}` is cut off: it needs {needed} byte(s), {available} remain")]
    #[diagnostic(
        code(bag_truncated),
        help("the message is cut off or its lengths lie; is the bag damaged?")
    )]
    Truncated {
        /// The member.
        field: String,
        /// How many bytes it needs.
        needed: usize,
        /// How many there are.
        available: usize,
    },

    /// A string member is not UTF-8.
    #[error("`{field}` is not UTF-8 text")]
    #[diagnostic(
        code(bag_not_text),
        help("ROS 2 strings are UTF-8; is the message another type?")
    )]
    NotText {
        /// The member.
        field: String,
    },

    /// The points have no `x`, `y` or `z` field.
    #[error("the points have no `x`, `y` and `z` fields (their fields: {fields})")]
    #[diagnostic(
        code(bag_no_xyz),
        help("secc reads point positions from fields named `x`, `y` and `z`")
    )]
    NoXyz {
        /// The fields it has.
        fields: String,
    },

    /// A field secc reads has a datatype it cannot read there.
    #[error("field `{field}` has datatype {datatype}, which secc does not read there")]
    #[diagnostic(
        code(bag_unsupported_datatype),
        help("`{field}` must be {expected} (PointField datatypes: 1 INT8 ... 8 FLOAT64)")
    )]
    UnsupportedDatatype {
        /// The field.
        field: String,
        /// Its datatype code.
        datatype: u8,
        /// The datatypes read for it.
        expected: &'static str,
    },

    /// `point_step`, `row_step` or a field's offset does not fit the layout.
    #[error("`{field}` does not fit the point layout: {why}")]
    #[diagnostic(
        code(bag_bad_layout),
        help("a point's fields must lie within `point_step`, a row's points within `row_step`")
    )]
    BadLayout {
        /// The field or member.
        field: String,
        /// What does not fit.
        why: String,
    },

    /// `height` × `width` is more than secc reads.
    #[error("{points} points is more than secc reads")]
    #[diagnostic(
        code(bag_too_many_points),
        help("secc reads at most 50 000 000 points a cloud; downsample the cloud")
    )]
    TooManyPoints {
        /// `height` × `width`.
        points: u64,
    },

    /// The points have no label field (and labels are needed).
    #[error("the points have no `{field}` field (their fields: {fields})")]
    #[diagnostic(
        code(bag_no_label_field),
        help(
            "name the label field with `--label-field`, or segment the raw cloud with \
             `--segment`"
        )
    )]
    NoLabelField {
        /// The label field looked for.
        field: String,
        /// The fields it has.
        fields: String,
    },
}
