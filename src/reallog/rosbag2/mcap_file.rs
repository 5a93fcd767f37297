//! Messages of MCAP files, streamed record by record (the `mcap` crate's
//! sans-I/O linear reader): memory holds one chunk's records at a time,
//! whatever the length of the bag.

use super::super::ReadError;
use super::{Raw, Source, Topic};
use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
use std::collections::{BTreeSet, HashMap, VecDeque};
use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// The longest record (and chunk buffer) read: 256 MiB.
pub const MAX_RECORD_BYTES: usize = 256 << 20;

struct Channel {
    topic: Rc<str>,
    type_name: Rc<str>,
    encoding: Rc<str>,
}

/// The messages of MCAP files, in file order.
pub struct McapSource {
    files: VecDeque<PathBuf>,
    current: Option<(PathBuf, File, LinearReader)>,
    schemas: HashMap<u16, Rc<str>>,
    channels: HashMap<u16, Channel>,
    wanted: BTreeSet<String>,
    messages: u64,
}

fn fail(file: &Path, messages: u64, message: String) -> ReadError {
    ReadError::Bag {
        file: file.to_path_buf(),
        at: format!("after message {messages}"),
        message,
    }
}

impl McapSource {
    /// The messages of `files`; those of topics not `wanted` come without
    /// their data.
    pub fn new(files: &[PathBuf], wanted: BTreeSet<String>) -> Self {
        McapSource {
            files: files.iter().cloned().collect(),
            current: None,
            schemas: HashMap::new(),
            channels: HashMap::new(),
            wanted,
            messages: 0,
        }
    }

    /// The topics of an MCAP file without `metadata.yaml`: one pass over
    /// its records (constant memory).
    pub fn topics(files: &[PathBuf]) -> Result<Vec<Topic>, ReadError> {
        let mut s = McapSource::new(files, BTreeSet::new());
        while let Some(m) = s.next_message() {
            m?;
        }
        let mut seen: Vec<Topic> = s
            .channels
            .values()
            .map(|c| Topic {
                name: c.topic.to_string(),
                type_name: c.type_name.to_string(),
            })
            .collect();
        seen.sort_by(|a, b| a.name.cmp(&b.name));
        seen.dedup();
        Ok(seen)
    }

    fn open_next(&mut self) -> Result<bool, ReadError> {
        let Some(p) = self.files.pop_front() else {
            return Ok(false);
        };
        let f = crate::bounded::open_regular(&p).map_err(|cause| ReadError::Io {
            file: p.clone(),
            cause,
        })?;
        let opts = LinearReaderOptions::default()
            .with_validate_chunk_crcs(true)
            .with_record_length_limit(MAX_RECORD_BYTES);
        self.current = Some((p, f, LinearReader::new_with_options(opts)));
        self.schemas.clear();
        self.channels.clear();
        Ok(true)
    }

    /// One record of the current file: a message (`Some`), another record
    /// or the end of the file (`None`, and `current` is cleared).
    fn step(&mut self) -> Result<Option<Raw>, ReadError> {
        let (path, file, reader) = self.current.as_mut().expect("a file is open");
        let n = self.messages;
        let event = match reader.next_event() {
            None => {
                self.current = None;
                return Ok(None);
            }
            Some(e) => e.map_err(|e| fail(path, n, format!("not a valid MCAP file: {e}")))?,
        };
        let (opcode, data) = match event {
            LinearReadEvent::ReadRequest(need) => {
                let k = file
                    .read(reader.insert(need))
                    .map_err(|e| fail(path, n, format!("cannot read: {e}")))?;
                reader.notify_read(k);
                return Ok(None);
            }
            LinearReadEvent::Record { opcode, data } => (opcode, data),
        };
        let record = mcap::parse_record(opcode, data)
            .map_err(|e| fail(path, n, format!("a damaged record: {e}")))?;
        match record {
            Record::Schema { header, .. } => {
                self.schemas.insert(header.id, header.name.into());
            }
            Record::Channel(c) => {
                let type_name = self
                    .schemas
                    .get(&c.schema_id)
                    .cloned()
                    .unwrap_or_else(|| "(no schema)".into());
                self.channels.insert(
                    c.id,
                    Channel {
                        topic: c.topic.into(),
                        type_name,
                        encoding: c.message_encoding.into(),
                    },
                );
            }
            Record::Message { header, data } => {
                self.messages += 1;
                let c = self.channels.get(&header.channel_id).ok_or_else(|| {
                    fail(
                        path,
                        n,
                        format!(
                            "a message on channel {} that no channel record declares",
                            header.channel_id
                        ),
                    )
                })?;
                let wanted = self.wanted.contains(&*c.topic);
                return Ok(Some(Raw {
                    topic: c.topic.clone(),
                    type_name: c.type_name.clone(),
                    encoding: c.encoding.clone(),
                    log_time: header.log_time,
                    data: wanted.then(|| data.into_owned()),
                }));
            }
            _ => {}
        }
        Ok(None)
    }
}

impl Source for McapSource {
    fn next_message(&mut self) -> Option<Result<Raw, ReadError>> {
        loop {
            if self.current.is_none() {
                match self.open_next() {
                    Ok(true) => {}
                    Ok(false) => return None,
                    Err(e) => return Some(Err(e)),
                }
            }
            match self.step() {
                Ok(Some(m)) => return Some(Ok(m)),
                Ok(None) => continue,
                Err(e) => {
                    self.files.clear();
                    self.current = None;
                    return Some(Err(e));
                }
            }
        }
    }
}
