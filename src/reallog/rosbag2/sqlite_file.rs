//! Messages of rosbag2 SQLite3 databases (`.db3`): table `topics` (id,
//! name, type, serialization_format) and table `messages` (id, topic_id,
//! timestamp, data), read in pages of [`PAGE`] messages in the order they
//! were recorded (by id), so memory holds one page whatever the bag's
//! length.

use super::super::ReadError;
use super::{Raw, Source, Topic};
use rusqlite::{Connection, OpenFlags};
use std::collections::{BTreeSet, HashMap, VecDeque};
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// Messages read from the database at a time.
pub const PAGE: usize = 64;

struct TopicRow {
    name: Rc<str>,
    type_name: Rc<str>,
    encoding: Rc<str>,
}

struct Db {
    path: PathBuf,
    conn: Connection,
    topics: HashMap<i64, TopicRow>,
    last_id: i64,
}

/// The messages of SQLite3 bag files, in order.
pub struct SqliteSource {
    files: VecDeque<PathBuf>,
    current: Option<Db>,
    page: VecDeque<Raw>,
    wanted: BTreeSet<String>,
    messages: u64,
}

fn fail(file: &Path, at: &str, message: String) -> ReadError {
    ReadError::Bag {
        file: file.to_path_buf(),
        at: at.to_string(),
        message,
    }
}

fn open(path: &Path) -> Result<Db, ReadError> {
    crate::bounded::open_regular(path).map_err(|cause| ReadError::Io {
        file: path.to_path_buf(),
        cause,
    })?;
    refuse_pending_wal(path)?;
    let conn = Connection::open_with_flags(
        immutable_uri(path),
        OpenFlags::SQLITE_OPEN_READ_ONLY
            | OpenFlags::SQLITE_OPEN_URI
            | OpenFlags::SQLITE_OPEN_NO_MUTEX,
    )
    .map_err(|e| fail(path, "open", format!("not an SQLite3 database: {e}")))?;
    let topics = read_topics(path, &conn)?;
    Ok(Db {
        path: path.to_path_buf(),
        conn,
        topics,
        last_id: i64::MIN,
    })
}

/// The `file:` URI that opens `path` read-only and immutable: SQLite
/// writes nothing beside an input (no `-shm` or `-wal` file of a WAL-mode
/// bag, no lock), so a bag in a read-only directory is read too. The path
/// is made absolute; every byte but letters, digits and `/-._~` is
/// percent-encoded (`?`, `#`, `%`, spaces, non-ASCII names).
fn immutable_uri(path: &Path) -> String {
    use std::os::unix::ffi::OsStrExt;
    let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut uri = String::from("file://");
    for &b in abs.as_os_str().as_bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri + "?mode=ro&immutable=1"
}

/// A WAL-mode database whose `-wal` file is not empty was not closed (the
/// recorder was killed): its last messages are in that file, which an
/// immutable read ignores. Refused rather than read short.
fn refuse_pending_wal(path: &Path) -> Result<(), ReadError> {
    let mut wal = path.as_os_str().to_owned();
    wal.push("-wal");
    let wal = PathBuf::from(wal);
    match std::fs::metadata(&wal) {
        Ok(m) if m.len() > 0 => Err(fail(
            path,
            "open",
            format!(
                "{} holds {} bytes not yet in the database (the recording was not closed); they are not read, as nothing is written into an input: checkpoint it first (sqlite3 {} 'PRAGMA wal_checkpoint(TRUNCATE)', on a copy if need be)",
                wal.display(),
                m.len(),
                path.display()
            ),
        )),
        _ => Ok(()),
    }
}

fn read_topics(path: &Path, conn: &Connection) -> Result<HashMap<i64, TopicRow>, ReadError> {
    let bad = |e: rusqlite::Error| {
        fail(
            path,
            "table topics",
            format!(
                "not a rosbag2 database (table topics with id, name, type, serialization_format): {e}"
            ),
        )
    };
    let mut st = conn
        .prepare("SELECT id, name, type, serialization_format FROM topics")
        .map_err(bad)?;
    let rows = st
        .query_map([], |r| {
            Ok((
                r.get::<_, i64>(0)?,
                r.get::<_, String>(1)?,
                r.get::<_, String>(2)?,
                r.get::<_, String>(3)?,
            ))
        })
        .map_err(bad)?;
    let mut m = HashMap::new();
    for row in rows {
        let (id, name, ty, enc) = row.map_err(bad)?;
        m.insert(
            id,
            TopicRow {
                name: name.into(),
                type_name: ty.into(),
                encoding: enc.into(),
            },
        );
    }
    Ok(m)
}

impl SqliteSource {
    /// The messages of `files`; those of topics not `wanted` come without
    /// their data.
    pub fn new(files: &[PathBuf], wanted: BTreeSet<String>) -> Self {
        SqliteSource {
            files: files.iter().cloned().collect(),
            current: None,
            page: VecDeque::new(),
            wanted,
            messages: 0,
        }
    }

    /// The topics of the databases.
    pub fn topics(files: &[PathBuf]) -> Result<Vec<Topic>, ReadError> {
        let mut v = Vec::new();
        for f in files {
            for t in open(f)?.topics.values() {
                v.push(Topic {
                    name: t.name.to_string(),
                    type_name: t.type_name.to_string(),
                });
            }
        }
        v.sort_by(|a, b| a.name.cmp(&b.name));
        v.dedup();
        Ok(v)
    }

    /// The next page of the current database (empty at its end).
    fn fill(&mut self) -> Result<(), ReadError> {
        let db = self.current.as_mut().expect("a database is open");
        let at = format!("after message {}", self.messages);
        let bad = |e: rusqlite::Error| {
            fail(
                &db.path,
                &at,
                format!("table messages (id, topic_id, timestamp, data): {e}"),
            )
        };
        let mut st = db
            .conn
            .prepare_cached(
                "SELECT id, topic_id, timestamp, data FROM messages WHERE id > ?1 ORDER BY id LIMIT ?2",
            )
            .map_err(bad)?;
        let mut rows = st.query((db.last_id, PAGE as i64)).map_err(bad)?;
        while let Some(r) = rows.next().map_err(bad)? {
            let id: i64 = r.get(0).map_err(bad)?;
            let topic: i64 = r.get(1).map_err(bad)?;
            let ts: i64 = r.get(2).map_err(bad)?;
            let t = db.topics.get(&topic).ok_or_else(|| {
                fail(
                    &db.path,
                    &format!("message id {id}"),
                    format!("topic_id {topic} is not in table topics"),
                )
            })?;
            let wanted = self.wanted.contains(&*t.name);
            let data = if wanted {
                let b = r.get_ref(3).map_err(bad)?;
                Some(
                    b.as_blob()
                        .map_err(|e| {
                            fail(&db.path, &format!("message id {id}"), format!("data: {e}"))
                        })?
                        .to_vec(),
                )
            } else {
                None
            };
            db.last_id = id;
            self.page.push_back(Raw {
                topic: t.name.clone(),
                type_name: t.type_name.clone(),
                encoding: t.encoding.clone(),
                log_time: ts.max(0) as u64,
                data,
            });
        }
        Ok(())
    }
}

impl Source for SqliteSource {
    fn next_message(&mut self) -> Option<Result<Raw, ReadError>> {
        loop {
            if let Some(m) = self.page.pop_front() {
                self.messages += 1;
                return Some(Ok(m));
            }
            if self.current.is_none() {
                let p = self.files.pop_front()?;
                match open(&p) {
                    Ok(db) => self.current = Some(db),
                    Err(e) => {
                        self.files.clear();
                        return Some(Err(e));
                    }
                }
            }
            if let Err(e) = self.fill() {
                self.files.clear();
                self.current = None;
                return Some(Err(e));
            }
            if self.page.is_empty() {
                self.current = None;
            }
        }
    }
}
