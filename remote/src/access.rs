//! Who may fly which vehicle: a secret key per vehicle and run.
//!
//! `swarm run --transport zenoh` makes a 128-bit key for every vehicle (from the system's
//! random source) and writes it, as 32 hex digits, to `keys/vehicle-N.key` in the run's
//! output directory (the directory 0700, each file 0600), and the gateway's Zenoh user
//! dictionary beside them. An agent proves twice that it holds vehicle `N`'s key:
//!
//! * **to Zenoh**, as user `vehicle-N` with the key as password (Zenoh's `usrpwd`
//!   authentication): a session without a known user and password is refused when it
//!   opens, before it can subscribe, query or publish anything;
//! * **to the gateway**, in every message: a join query and each uplink (command,
//!   beacon, telemetry) start with the key. The gateway forwards vehicle `N`'s uplink
//!   only when it carries vehicle `N`'s key and every id inside it is `N`; anything else
//!   is refused and counted, so an agent authenticated as vehicle 2 cannot command
//!   vehicle 3. (Zenoh does not say which session a sample came from, hence the key in
//!   the message; over `tls/` links nobody on the path can read it.)
//!
//! What a key does not protect: a process of the same user on the world's machine can
//! read the key files, as it can open the run's shared memory (docs/multi-host.md).

use std::fmt;
use std::io::{Read, Write};
use std::os::unix::fs::{DirBuilderExt, OpenOptionsExt, PermissionsExt};
use std::path::{Path, PathBuf};

/// Bytes of a vehicle's key.
pub const KEY_BYTES: usize = 16;

/// A vehicle's secret for one run.
#[derive(Clone, PartialEq, Eq)]
pub struct VehicleKey([u8; KEY_BYTES]);

/// Why a key or the keys of a run could not be had.
#[derive(Debug, thiserror::Error)]
pub enum KeyError {
    #[error("cannot {action} {}", path.display())]
    Io {
        action: &'static str,
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: not a vehicle key (32 hex digits)", path.display())]
    Malformed { path: PathBuf },
    #[error(
        "{}: group or others may read it (mode {mode:o}); a vehicle's key is its owner's only \
         (hint: chmod 600 {})",
        path.display(),
        path.display()
    )]
    Exposed { path: PathBuf, mode: u32 },
}

impl VehicleKey {
    /// A new key from the system's random source.
    pub fn generate() -> std::io::Result<VehicleKey> {
        let mut bytes = [0; KEY_BYTES];
        std::fs::File::open("/dev/urandom")?.read_exact(&mut bytes)?;
        Ok(VehicleKey(bytes))
    }

    /// The key in `path`, written by [`RunKeys::write`]: refused if group or others may
    /// read the file.
    pub fn load(path: &Path) -> Result<VehicleKey, KeyError> {
        let io = |action| {
            let path = path.to_owned();
            move |source| KeyError::Io {
                action,
                path,
                source,
            }
        };
        let mode = std::fs::metadata(path)
            .map_err(io("read"))?
            .permissions()
            .mode();
        if mode & 0o077 != 0 {
            return Err(KeyError::Exposed {
                path: path.to_owned(),
                mode: mode & 0o777,
            });
        }
        let text = std::fs::read_to_string(path).map_err(io("read"))?;
        VehicleKey::from_hex(text.trim()).ok_or_else(|| KeyError::Malformed {
            path: path.to_owned(),
        })
    }

    /// The key of 32 hex digits `text`.
    pub fn from_hex(text: &str) -> Option<VehicleKey> {
        if text.len() != 2 * KEY_BYTES || !text.is_ascii() {
            return None;
        }
        let mut bytes = [0; KEY_BYTES];
        for (byte, pair) in bytes.iter_mut().zip(text.as_bytes().chunks(2)) {
            *byte = u8::from_str_radix(std::str::from_utf8(pair).ok()?, 16).ok()?;
        }
        Some(VehicleKey(bytes))
    }

    /// The 32 hex digits (the Zenoh password).
    pub fn to_hex(&self) -> String {
        self.0.iter().map(|b| format!("{b:02x}")).collect()
    }

    pub fn as_bytes(&self) -> &[u8; KEY_BYTES] {
        &self.0
    }

    /// Whether `message` starts with this key; the comparison takes the same time
    /// wherever the first difference is, so a stranger's timing cannot guess it byte by
    /// byte.
    pub fn opens(&self, message: &[u8]) -> bool {
        let Some(given) = message.get(..KEY_BYTES) else {
            return false;
        };
        given
            .iter()
            .zip(&self.0)
            .fold(0u8, |diff, (a, b)| diff | (a ^ b))
            == 0
    }
}

impl fmt::Debug for VehicleKey {
    /// Never the key itself: errors and logs must not leak it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("VehicleKey(..)")
    }
}

/// The Zenoh user name of vehicle `id`'s agent.
pub fn user(id: u32) -> String {
    format!("vehicle-{id}")
}

/// Every vehicle's key of a run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunKeys {
    pub keys: Vec<VehicleKey>,
}

impl RunKeys {
    /// New keys for `vehicles` vehicles.
    pub fn generate(vehicles: usize) -> std::io::Result<RunKeys> {
        Ok(RunKeys {
            keys: (0..vehicles)
                .map(|_| VehicleKey::generate())
                .collect::<std::io::Result<_>>()?,
        })
    }

    /// Writes `dir` (created 0700): `vehicle-N.key` for each vehicle and
    /// [`USERS_FILE`], the gateway's Zenoh user dictionary, each 0600.
    pub fn write(&self, dir: &Path) -> Result<(), KeyError> {
        let io = |action, path: &Path| {
            let path = path.to_owned();
            move |source| KeyError::Io {
                action,
                path,
                source,
            }
        };
        std::fs::DirBuilder::new()
            .recursive(true)
            .mode(0o700)
            .create(dir)
            .map_err(io("create", dir))?;
        let mut users = String::with_capacity(self.keys.len() * 48);
        for (id, key) in self.keys.iter().enumerate() {
            let path = key_file(dir, id as u32);
            secret_file(&path, &format!("{}\n", key.to_hex())).map_err(io("write", &path))?;
            users.push_str(&format!("{}:{}\n", user(id as u32), key.to_hex()));
        }
        let path = dir.join(USERS_FILE);
        secret_file(&path, &users).map_err(io("write", &path))
    }

    /// The keys of `vehicles` vehicles in `dir`, as [`RunKeys::write`] left them.
    pub fn load(dir: &Path, vehicles: usize) -> Result<RunKeys, KeyError> {
        Ok(RunKeys {
            keys: (0..vehicles as u32)
                .map(|id| VehicleKey::load(&key_file(dir, id)))
                .collect::<Result<_, _>>()?,
        })
    }
}

/// The gateway's Zenoh user dictionary in a run's key directory.
pub const USERS_FILE: &str = "zenoh-users";

/// Vehicle `id`'s key file in a run's key directory.
pub fn key_file(dir: &Path, id: u32) -> PathBuf {
    dir.join(format!("vehicle-{id}.key"))
}

/// Writes `text` to a new file `path` that only its owner may read; whoever waits for
/// the file finds it whole (written beside it, then renamed).
fn secret_file(path: &Path, text: &str) -> std::io::Result<()> {
    if path.exists() {
        return Err(std::io::ErrorKind::AlreadyExists.into());
    }
    let mut partial = path.as_os_str().to_owned();
    partial.push(".partial");
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(0o600)
        .open(&partial)?;
    file.write_all(text.as_bytes())?;
    file.sync_all()?;
    std::fs::rename(&partial, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_written_load_back_and_only_their_owner_reads_them() {
        let dir = tempfile::tempdir().unwrap();
        let keys = RunKeys::generate(3).unwrap();
        assert_ne!(keys.keys[0], keys.keys[1], "two keys alike");
        let at = dir.path().join("keys");
        keys.write(&at).unwrap();
        assert_eq!(RunKeys::load(&at, 3).unwrap(), keys);
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&at), 0o700);
        assert_eq!(mode(&key_file(&at, 2)), 0o600);
        assert_eq!(mode(&at.join(USERS_FILE)), 0o600);
        let users = std::fs::read_to_string(at.join(USERS_FILE)).unwrap();
        assert_eq!(
            users.lines().nth(1).unwrap(),
            format!("vehicle-1:{}", keys.keys[1].to_hex())
        );
        // Writing again does not overwrite a run's keys.
        assert!(keys.write(&at).is_err());
    }

    #[test]
    fn a_key_others_may_read_or_a_malformed_one_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("k");
        std::fs::write(&path, "00112233445566778899aabbccddeeff\n").unwrap();
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o644)).unwrap();
        assert!(matches!(
            VehicleKey::load(&path),
            Err(KeyError::Exposed { mode: 0o644, .. })
        ));
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o600)).unwrap();
        assert!(VehicleKey::load(&path).is_ok());
        std::fs::write(&path, "0011").unwrap();
        assert!(matches!(
            VehicleKey::load(&path),
            Err(KeyError::Malformed { .. })
        ));
        assert!(VehicleKey::from_hex("zz112233445566778899aabbccddeeff").is_none());
    }

    #[test]
    fn only_its_key_opens_a_message() {
        let key = VehicleKey::from_hex("00112233445566778899aabbccddeeff").unwrap();
        let mut message = key.as_bytes().to_vec();
        message.extend_from_slice(b"command");
        assert!(key.opens(&message));
        message[15] ^= 1;
        assert!(!key.opens(&message));
        assert!(!key.opens(&key.as_bytes()[..15]), "a short message");
        assert_eq!(format!("{key:?}"), "VehicleKey(..)");
        assert_eq!(key.to_hex(), "00112233445566778899aabbccddeeff");
    }
}
