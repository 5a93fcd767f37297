//! Where a bag's messages are: a rosbag2 directory's `metadata.yaml`
//! (storage, files, topics), or a bare MCAP or SQLite3 file recognised by
//! its first bytes.

use super::super::ReadError;
use super::Topic;
use crate::bounded::{open_regular, read_text};
use std::io::Read;
use std::path::{Path, PathBuf};
use yaml_rust2::parser::{Event, Parser};
use yaml_rust2::{Yaml, YamlLoader};

/// The largest `metadata.yaml` read: 1 MiB (the metadata of a bag of
/// thousands of files and topics is a few hundred KiB).
const MAX_METADATA_BYTES: u64 = 1 << 20;

/// A bag's storage format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Storage {
    /// MCAP files.
    Mcap,
    /// SQLite3 databases (`.db3`).
    Sqlite3,
}

/// Where a bag's messages are.
#[derive(Clone, Debug)]
pub struct Layout {
    /// The storage format.
    pub storage: Storage,
    /// The storage files, in order.
    pub files: Vec<PathBuf>,
    /// The topics, when `metadata.yaml` lists them.
    pub topics: Option<Vec<Topic>>,
}

fn bad(file: &Path, at: &str, message: String) -> ReadError {
    ReadError::Bag {
        file: file.to_path_buf(),
        at: at.to_string(),
        message,
    }
}

/// The layout of the bag at `path`: a rosbag2 directory or one file.
pub fn layout(path: &Path) -> Result<Layout, ReadError> {
    if path.is_dir() {
        return directory(path);
    }
    let mut f = open_regular(path).map_err(|cause| ReadError::Io {
        file: path.to_path_buf(),
        cause,
    })?;
    let mut magic = [0u8; 16];
    let n = f.read(&mut magic).map_err(|e| ReadError::Io {
        file: path.to_path_buf(),
        cause: e.into(),
    })?;
    let storage = if magic[..n].starts_with(b"\x89MCAP") {
        Storage::Mcap
    } else if magic[..n].starts_with(b"SQLite format 3\0") {
        Storage::Sqlite3
    } else {
        return Err(bad(
            path,
            "start",
            "neither an MCAP file nor an SQLite3 database, nor a rosbag2 directory (with metadata.yaml)".into(),
        ));
    };
    Ok(Layout {
        storage,
        files: vec![path.to_path_buf()],
        topics: None,
    })
}

fn directory(dir: &Path) -> Result<Layout, ReadError> {
    let p = dir.join("metadata.yaml");
    let text = read_text(&p, MAX_METADATA_BYTES).map_err(|cause| ReadError::Io {
        file: p.clone(),
        cause,
    })?;
    refuse_aliases(&p, &text)?;
    let docs =
        YamlLoader::load_from_str(&text).map_err(|e| bad(&p, "YAML", format!("not YAML: {e}")))?;
    let info = &docs.first().unwrap_or(&Yaml::BadValue)["rosbag2_bagfile_information"];
    if info.is_badvalue() {
        return Err(bad(
            &p,
            "rosbag2_bagfile_information",
            "missing: not a rosbag2 metadata file".into(),
        ));
    }
    let storage = match info["storage_identifier"].as_str() {
        Some("mcap") => Storage::Mcap,
        Some("sqlite3") => Storage::Sqlite3,
        other => {
            return Err(bad(
                &p,
                "storage_identifier",
                format!("{other:?}: the storages read are \"mcap\" and \"sqlite3\""),
            ));
        }
    };
    if let Some(c) = info["compression_format"].as_str()
        && !c.is_empty()
    {
        return Err(bad(
            &p,
            "compression_format",
            format!(
                "\"{c}\": a compressed bag is not read; decompress it first (ros2 bag decompress)"
            ),
        ));
    }
    let files: Vec<PathBuf> = match info["relative_file_paths"].as_vec() {
        Some(v) if !v.is_empty() => v
            .iter()
            .map(|f| {
                f.as_str()
                    .map(|s| dir.join(s))
                    .ok_or_else(|| bad(&p, "relative_file_paths", format!("{f:?} is not a path")))
            })
            .collect::<Result<_, _>>()?,
        _ => {
            return Err(bad(
                &p,
                "relative_file_paths",
                "missing or empty: the bag's storage files are not named".into(),
            ));
        }
    };
    Ok(Layout {
        storage,
        files,
        topics: topics(&p, info)?,
    })
}

/// Refuse YAML anchors (`&a`) and aliases (`*a`) before the document is
/// built: rosbag2 writes none, and nested aliases expand a small file
/// into gigabytes. The parser's events are checked one by one, in
/// constant memory.
fn refuse_aliases(p: &Path, text: &str) -> Result<(), ReadError> {
    let mut parser = Parser::new_from_str(text);
    loop {
        let (ev, mark) = parser
            .next_token()
            .map_err(|e| bad(p, "YAML", format!("not YAML: {e}")))?;
        let what = match ev {
            Event::StreamEnd => return Ok(()),
            Event::Alias(_) => "an alias (*name)",
            Event::Scalar(_, _, a, _) | Event::SequenceStart(a, _) | Event::MappingStart(a, _)
                if a != 0 =>
            {
                "an anchor (&name)"
            }
            _ => continue,
        };
        return Err(bad(
            p,
            &format!("line {}", mark.line()),
            format!(
                "{what}: rosbag2 metadata has no YAML anchors or aliases, and they are not expanded (nested aliases can blow a small file up to gigabytes); write the values out"
            ),
        ));
    }
}

/// `topics_with_message_count`, if present.
fn topics(p: &Path, info: &Yaml) -> Result<Option<Vec<Topic>>, ReadError> {
    let Some(v) = info["topics_with_message_count"].as_vec() else {
        return Ok(None);
    };
    v.iter()
        .map(|t| {
            let m = &t["topic_metadata"];
            match (m["name"].as_str(), m["type"].as_str()) {
                (Some(name), Some(ty)) => Ok(Topic {
                    name: name.to_string(),
                    type_name: ty.to_string(),
                }),
                _ => Err(bad(
                    p,
                    "topics_with_message_count",
                    "a topic without topic_metadata.name and .type".into(),
                )),
            }
        })
        .collect::<Result<_, _>>()
        .map(Some)
}
