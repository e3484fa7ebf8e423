//! Compiles `proto/swarm/recording.proto`, the one declaration of swarm's recorded
//! messages, with protox (a protobuf compiler in Rust: no `protoc` needed): prost-build
//! makes the Rust types (`OUT_DIR/swarm.rs`, included by `proto.rs`), and the descriptor
//! set every `swarm.*` channel's schema carries is written beside them
//! (`OUT_DIR/recording.fds`, without source info, as a reader needs it).

use std::path::PathBuf;

use prost::Message as _;

fn main() {
    let proto = "proto/swarm/recording.proto";
    println!("cargo:rerun-if-changed={proto}");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let files = protox::compile([proto], ["proto"]).unwrap_or_else(|e| panic!("{proto}: {e}"));
    let mut lean = files.clone();
    for file in &mut lean.file {
        file.source_code_info = None;
    }
    std::fs::write(out.join("recording.fds"), lean.encode_to_vec()).expect("OUT_DIR is writable");
    prost_build::Config::new()
        .compile_fds(files)
        .unwrap_or_else(|e| panic!("{proto}: {e}"));
}
