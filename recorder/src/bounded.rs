//! Reading an MCAP file someone else may have damaged or forged, with every length
//! bounded by what the file can hold: the readers of a recording (`Recording::open`,
//! `inspect`, `recover`) never allocate what a corrupted length field claims.
//!
//! The mcap crate's readers trust a chunk's `uncompressed_size` (they reserve it before
//! decompressing), so a flipped bit there asks for up to 2⁶⁴ bytes and aborts the process.
//! Here the linear reader hands over whole chunks, no record longer than the file
//! ([`record_length_limit`]), and each is decompressed and split into records by
//! [`chunk_records`], which refuses a size above [`chunk_size_limit`]; [`messages`] walks a
//! file's messages on it.

use std::collections::HashMap;

use mcap::McapError;
use mcap::records::{Record, op};
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

/// The longest record outside a chunk that a reader of a file of `len` bytes accepts: no
/// record can be longer than the file, so a forged length costs at most the file's size.
pub(crate) fn record_length_limit(len: u64) -> usize {
    usize::try_from(len).unwrap_or(usize::MAX)
}

/// The most a chunk of a file of `len` bytes may decompress to, and so the most a reader
/// allocates for one: the file's size or 64 MiB, whichever is more (a chunk may be
/// compressed) — beyond anything the recorder writes (chunks of 1 MiB; a frame of 1 000
/// vehicles is 0.1 MB), and a bound however large a damaged field claims to be.
pub(crate) fn chunk_size_limit(len: u64) -> usize {
    const AT_LEAST: u64 = 64 << 20;
    usize::try_from(len.max(AT_LEAST)).unwrap_or(usize::MAX)
}

/// The records of a chunk whose header is `header` and whose (compressed) records are
/// `data`, or why it is damaged: an uncompressed size above `limit`, a compression other
/// than none or zstd, data that does not decompress to exactly that size, a CRC that does
/// not match, or a record that does not end inside the chunk or does not parse.
pub(crate) fn chunk_records(
    header: &mcap::records::ChunkHeader,
    data: &[u8],
    limit: usize,
) -> Result<Vec<Record<'static>>, McapError> {
    let size = usize::try_from(header.uncompressed_size)
        .ok()
        .filter(|&size| size <= limit)
        .ok_or(McapError::ChunkTooLarge(header.uncompressed_size))?;
    let decompressed: std::borrow::Cow<'_, [u8]> = match header.compression.as_str() {
        "" => data.into(),
        "zstd" => zstd::bulk::decompress(data, size)
            .map_err(|e| McapError::DecompressionError(e.to_string()))?
            .into(),
        other => return Err(McapError::UnsupportedCompression(other.to_owned())),
    };
    if decompressed.len() != size {
        return Err(McapError::DecompressionError(format!(
            "the chunk holds {} bytes, its header says {size}",
            decompressed.len()
        )));
    }
    let calculated = crc32fast::hash(&decompressed);
    if header.uncompressed_crc != 0 && calculated != header.uncompressed_crc {
        return Err(McapError::BadChunkCrc {
            saved: header.uncompressed_crc,
            calculated,
        });
    }
    let mut records = Vec::new();
    let mut rest = &decompressed[..];
    while let Some((&opcode, after)) = rest.split_first() {
        let len = after
            .get(..8)
            .map(|b| u64::from_le_bytes(b.try_into().expect("eight bytes")))
            .ok_or(McapError::UnexpectedEoc)?;
        let len = usize::try_from(len)
            .ok()
            .filter(|&l| l <= after.len() - 8)
            .ok_or(McapError::UnexpectedEoc)?;
        let body = &after[8..8 + len];
        records.push(mcap::parse_record(opcode, body)?.into_owned());
        rest = &after[8 + len..];
    }
    Ok(records)
}

/// One message of a file: its channel (id, topic, message encoding and schema), its log
/// time and data.
pub struct Message<'a> {
    pub channel_id: u16,
    pub topic: &'a str,
    pub encoding: &'a str,
    /// The channel's schema; `None` for schema id 0 (no schema) or one the file never
    /// declared.
    pub schema: Option<&'a Schema>,
    pub log_time: u64,
    pub data: &'a [u8],
}

/// A schema as the file declares it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Schema {
    pub name: String,
    pub encoding: String,
    pub data: Vec<u8>,
}

/// Calls `each` on every message of the MCAP file `bytes`, in file order, through the
/// channels declared before it. Any damage — a record that does not fit, a chunk that does
/// not decompress or check, a message of an undeclared channel — is an error, as the mcap
/// crate's message stream makes it, with no allocation beyond those bounds.
pub fn messages<E>(
    bytes: &[u8],
    mut each: impl FnMut(Message<'_>) -> Result<(), E>,
) -> Result<(), MessagesError<E>> {
    let len = bytes.len() as u64;
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_emit_chunks(true)
            .with_record_length_limit(record_length_limit(len)),
    );
    let mut schemas: HashMap<u16, Schema> = HashMap::new();
    let mut channels: HashMap<u16, (String, String, u16)> = HashMap::new();
    let mut rest = bytes;
    let mut handle = |record: Record<'_>| -> Result<(), MessagesError<E>> {
        match record {
            Record::Schema { header, data } => {
                let schema = Schema {
                    name: header.name,
                    encoding: header.encoding,
                    data: data.into_owned(),
                };
                schemas.insert(header.id, schema);
            }
            Record::Channel(c) => {
                channels.insert(c.id, (c.topic, c.message_encoding, c.schema_id));
            }
            Record::Message { header, data } => {
                let (topic, encoding, schema_id) =
                    channels.get(&header.channel_id).ok_or(MessagesError::Mcap(
                        McapError::UnknownChannel(header.sequence, header.channel_id),
                    ))?;
                each(Message {
                    channel_id: header.channel_id,
                    topic,
                    encoding,
                    schema: schemas.get(schema_id),
                    log_time: header.log_time,
                    data: &data,
                })
                .map_err(MessagesError::Message)?;
            }
            _ => {}
        }
        Ok(())
    };
    while let Some(event) = reader.next_event() {
        match event.map_err(MessagesError::Mcap)? {
            LinearReadEvent::ReadRequest(need) => {
                let n = need.min(rest.len());
                reader.insert(n).copy_from_slice(&rest[..n]);
                reader.notify_read(n);
                rest = &rest[n..];
            }
            LinearReadEvent::Record { opcode, data } => {
                if opcode == op::DATA_END {
                    break;
                }
                match mcap::parse_record(opcode, data).map_err(MessagesError::Mcap)? {
                    Record::Chunk { header, data } => {
                        let records = chunk_records(&header, &data, chunk_size_limit(len))
                            .map_err(MessagesError::Mcap)?;
                        for record in records {
                            handle(record)?;
                        }
                    }
                    record => handle(record)?,
                }
            }
        }
    }
    Ok(())
}

/// Why [`messages`] stopped.
#[derive(Debug)]
pub enum MessagesError<E> {
    /// The file's structure: a record that does not fit or parse, a damaged chunk, an
    /// unknown channel.
    Mcap(McapError),
    /// Why `each` refused a message.
    Message(E),
}
