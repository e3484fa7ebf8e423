//! The protobuf descriptor of swarm's channels: the descriptor set the build compiles from
//! `proto/swarm/recording.proto` (file `swarm/recording.proto`, package `swarm`), which
//! every `swarm.*` channel's schema carries, so that any protobuf reader decodes the
//! messages with what the file holds. The [`proto`](super::proto) types come from the same
//! file; the recorder's tests encode every message and check each field on the wire
//! against this descriptor.

/// The serialized `FileDescriptorSet` of `swarm/recording.proto`, without source info.
const FILE_DESCRIPTOR_SET: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/recording.fds"));

/// The schema data of every `swarm.*` channel.
pub(super) fn file_descriptor_set() -> Vec<u8> {
    FILE_DESCRIPTOR_SET.to_vec()
}
