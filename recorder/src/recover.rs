//! Rebuilding a recording whose writer was killed ([`recover()`]): a new, complete file
//! (chunk indexes, statistics, summary, footer) with every message of the original's
//! intact chunks, written beside it and renamed into place.
//!
//! The original is read with the mcap crate's linear reader, whole chunk records at a
//! time, no record longer than the file (module `bounded`): a chunk is kept only if it
//! decompresses to its stated size within `bounded::chunk_size_limit`, its CRC matches
//! and every record in it parses, a damaged chunk
//! whose length is intact is skipped, and the first record that does not end inside the
//! file (the chunk the writer had open, whose length and CRC it had not yet written) ends
//! the reading; the bytes from there on are dropped. Schemas, channels, messages and metadata
//! are carried over with their ids, sequence numbers and times; the indexes and the
//! summary are written anew. Attachments, which swarm does not write, are not.

use std::collections::HashSet;
use std::fs::File;
use std::io::{BufWriter, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use mcap::McapError;
use mcap::records::{Record, op};
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

use super::bounded::{chunk_records, chunk_size_limit, record_length_limit};
use super::inspect;

/// What [`recover()`] found and did.
#[derive(Debug, Clone, PartialEq)]
pub enum Recovery {
    /// The file is complete: every chunk intact, a summary that agrees with the messages
    /// and a footer. Nothing was written.
    Complete {
        messages: u64,
        log_time_range_ns: Option<(u64, u64)>,
    },
    /// A complete file was written from the intact part of the original.
    Rebuilt(Recovered),
}

/// What a rebuilt file holds and what was dropped.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recovered {
    /// The file written.
    pub written: PathBuf,
    /// Where the original is kept, when it was recovered in place.
    pub backup: Option<PathBuf>,
    /// Size of the original.
    pub original_bytes: u64,
    /// Intact chunks kept.
    pub chunks: u64,
    /// Messages kept, and their first and last log time.
    pub messages: u64,
    pub log_time_range_ns: Option<(u64, u64)>,
    /// Bytes of the original dropped: damaged chunks and the unreadable end.
    pub dropped_bytes: u64,
    /// Chunks skipped because they failed to decompress or their CRC.
    pub damaged_chunks: u64,
    /// Messages dropped because their channel was in a damaged chunk.
    pub orphaned_messages: u64,
    /// Where the reading stopped before the data section's end, and why.
    pub end: Option<DamagedEnd>,
}

/// Where the reading of a file the writer never finished stopped.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DamagedEnd {
    /// Byte offset of the first record that does not end inside the file: mostly the
    /// chunk the writer had open.
    pub offset: u64,
    /// Why it cannot be read.
    pub reason: String,
}

/// Why a recording could not be recovered.
#[derive(Debug, thiserror::Error)]
pub enum RecoverError {
    #[error("cannot read recording {}", file.display())]
    Read {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file does not start like an MCAP file.
    #[error("{} is not an MCAP recording", file.display())]
    NotMcap {
        file: PathBuf,
        #[source]
        source: McapError,
    },
    #[error("cannot write the recovered recording {}", file.display())]
    Write {
        file: PathBuf,
        #[source]
        source: McapError,
    },
    /// A file could not be created, synced or renamed.
    #[error("cannot {what} {}", file.display())]
    File {
        what: &'static str,
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Recovering in place would replace an earlier backup.
    #[error(
        "{} exists, the original of an earlier recovery (hint: move it away, or write the \
         recovered file elsewhere with --out)",
        backup.display()
    )]
    BackupExists { backup: PathBuf },
}

/// The name the original of a file recovered in place is kept under: `run.mcap.damaged`.
pub fn backup_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_owned();
    name.push(".damaged");
    path.with_file_name(name)
}

/// Whether the file ends with the MCAP magic, as a file whose writer finished does: a quick
/// look at the last bytes, not a check of the file.
pub fn is_finished(path: &Path) -> std::io::Result<bool> {
    let mut file = File::open(path)?;
    let len = file.metadata()?.len();
    if len < 2 * mcap::MAGIC.len() as u64 {
        return Ok(false);
    }
    let mut end = [0; 8];
    file.seek(SeekFrom::End(-(end.len() as i64)))?;
    file.read_exact(&mut end)?;
    Ok(end == mcap::MAGIC)
}

/// Recovers the recording at `path`. A complete file is left as it is. Otherwise a
/// complete file is rebuilt from its intact chunks, written to a temporary file beside the
/// target and renamed: to `out`, or, without `out`, in place of `path`, whose original is
/// then kept as [`backup_path`]. Running it again on its result finds it complete.
pub fn recover(path: &Path, out: Option<&Path>) -> Result<Recovery, RecoverError> {
    if let Ok(found) = inspect(path)
        && found.summary_agrees()
    {
        return Ok(Recovery::Complete {
            messages: found.messages,
            log_time_range_ns: found.log_time_range_ns,
        });
    }
    let target = out.unwrap_or(path);
    let backup = out.is_none().then(|| backup_path(path));
    if let Some(backup) = backup.as_ref().filter(|b| b.exists()) {
        return Err(RecoverError::BackupExists {
            backup: backup.clone(),
        });
    }
    let read_error = |source| RecoverError::Read {
        file: path.to_owned(),
        source,
    };
    let mut source = File::open(path).map_err(read_error)?;
    let original_bytes = source.metadata().map_err(read_error)?.len();

    let dir = match target.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    let file_error = |what, file: &Path| {
        let file = file.to_owned();
        move |source| RecoverError::File { what, file, source }
    };
    let temp = tempfile::Builder::new()
        .prefix(".recovering-")
        .suffix(".mcap")
        .tempfile_in(dir)
        .map_err(file_error("create a temporary file in", dir))?;
    let write_error = |source| RecoverError::Write {
        file: target.to_owned(),
        source,
    };
    let options = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .compression_threads(0);
    let out_file = temp.reopen().map_err(file_error("open", temp.path()))?;
    let mut writer = options
        .create(BufWriter::with_capacity(1 << 16, out_file))
        .map_err(write_error)?;
    let mut recovered = copy_intact(&mut source, original_bytes, &mut writer, path)?;
    writer.finish().map_err(write_error)?;
    writer
        .into_inner()
        .into_inner()
        .map_err(|e| file_error("write", target)(e.into_error()))?
        .sync_all()
        .map_err(file_error("sync", target))?;

    // The recovered file is readable by whoever could read the original.
    let permissions = source.metadata().map_err(read_error)?.permissions();
    std::fs::set_permissions(temp.path(), permissions)
        .map_err(file_error("set the permissions of", temp.path()))?;
    if let Some(backup) = &backup {
        std::fs::rename(path, backup).map_err(file_error("keep the original as", backup))?;
    }
    temp.persist(target)
        .map_err(|e| file_error("rename the recovered file to", target)(e.error))?;
    recovered.written = target.to_owned();
    recovered.backup = backup;
    recovered.original_bytes = original_bytes;
    Ok(Recovery::Rebuilt(recovered))
}

type Writer = mcap::Writer<BufWriter<File>>;

/// Copies every schema, channel, message and metadata record of the intact part of
/// `source` into `writer`.
fn copy_intact(
    source: &mut File,
    len: u64,
    writer: &mut Writer,
    path: &Path,
) -> Result<Recovered, RecoverError> {
    let write_error = |source| RecoverError::Write {
        file: path.to_owned(),
        source,
    };
    // Whole chunk records: one that does not end inside the file is an error at once.
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_emit_chunks(true)
            .with_record_length_limit(record_length_limit(len)),
    );
    let mut kept = Recovered::default();
    let mut channels = HashSet::new();
    let mut offset = mcap::MAGIC.len() as u64;
    let mut seen_header = false;
    let stop = loop {
        let Some(event) = reader.next_event() else {
            break None;
        };
        let (opcode, data) = match event {
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let read = read_some(source, reader.insert(need)).map_err(|source| {
                    RecoverError::Read {
                        file: path.to_owned(),
                        source,
                    }
                })?;
                reader.notify_read(read);
                continue;
            }
            Ok(LinearReadEvent::Record { opcode, data }) => (opcode, data),
            Err(e) if !seen_header => {
                return Err(RecoverError::NotMcap {
                    file: path.to_owned(),
                    source: e,
                });
            }
            Err(e) => break Some(e),
        };
        let size = 1 + 8 + data.len() as u64;
        if opcode == op::DATA_END {
            break None;
        }
        seen_header = true;
        match mcap::parse_record(opcode, data) {
            Ok(Record::Chunk { header, data }) => {
                match chunk_records(&header, &data, chunk_size_limit(len)) {
                    Ok(records) => {
                        for record in records {
                            copy(record, writer, &mut channels, &mut kept).map_err(write_error)?;
                        }
                        kept.chunks += 1;
                    }
                    Err(_) => {
                        kept.damaged_chunks += 1;
                        kept.dropped_bytes += size;
                    }
                }
            }
            Ok(record) => copy(record, writer, &mut channels, &mut kept).map_err(write_error)?,
            Err(e) => break Some(e),
        }
        offset += size;
    };
    if let Some(error) = stop {
        kept.dropped_bytes += len - offset;
        let reason = match error {
            McapError::RecordTooLarge {
                opcode: op::CHUNK, ..
            } => "a chunk its writer never closed".to_owned(),
            McapError::UnexpectedEof => "the file ends inside a record".to_owned(),
            other => other.to_string(),
        };
        kept.end = Some(DamagedEnd { offset, reason });
    }
    Ok(kept)
}

/// Copies one record; what the writer makes anew (indexes, summary) is left out.
fn copy(
    record: Record,
    writer: &mut Writer,
    channels: &mut HashSet<u16>,
    kept: &mut Recovered,
) -> Result<(), McapError> {
    match record {
        Record::Schema { header, data } => {
            writer.add_schema_with_id(header.id, &header.name, &header.encoding, &data)?;
        }
        Record::Channel(c) => {
            writer.add_channel_with_id(
                c.id,
                c.schema_id,
                &c.topic,
                &c.message_encoding,
                &c.metadata,
            )?;
            channels.insert(c.id);
        }
        Record::Message { header, data } => {
            if !channels.contains(&header.channel_id) {
                kept.orphaned_messages += 1;
                return Ok(());
            }
            writer.write_to_known_channel(&header, &data)?;
            kept.messages += 1;
            widen(&mut kept.log_time_range_ns, header.log_time);
        }
        Record::Metadata(m) => writer.write_metadata(&m)?,
        _ => {}
    }
    Ok(())
}

fn widen(range: &mut Option<(u64, u64)>, t: u64) {
    *range = Some(match *range {
        None => (t, t),
        Some((min, max)) => (min.min(t), max.max(t)),
    });
}

fn read_some(source: &mut File, into: &mut [u8]) -> std::io::Result<usize> {
    loop {
        match source.read(into) {
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            result => return result,
        }
    }
}
