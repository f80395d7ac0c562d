//! Reading a scenario file: only regular files, at most [`MAX_SCENARIO_BYTES`].

use std::io::Read;
use std::path::Path;

use crate::ScenarioError;

/// The largest scenario file read: 16 MiB (16 777 216 bytes). A scenario is a few kilobytes; the
/// limit keeps a wrong path (a log, an image) from being read into memory.
pub const MAX_SCENARIO_BYTES: u64 = 16 * 1024 * 1024;

/// Reads `path` as UTF-8 text. The file type and size are checked with its metadata **before** it
/// is opened, so a FIFO without a writer, a device (`/dev/zero`) or a directory is refused at once
/// instead of blocking or filling memory; the read itself is capped too, in case the file grows.
pub(crate) fn read_scenario_text(path: &Path) -> Result<String, ScenarioError> {
    let io = |message: String| ScenarioError::Io {
        path: path.display().to_string(),
        message,
    };
    let meta = std::fs::metadata(path).map_err(|e| io(e.to_string()))?;
    if !meta.is_file() {
        return Err(io(format!(
            "not a regular file (it is {}); give the path of a .toml file",
            file_kind(&meta)
        )));
    }
    let too_big = |n: u64| {
        io(format!(
            "the file has {n} bytes, more than the limit of {MAX_SCENARIO_BYTES} bytes (16 MiB) for a scenario"
        ))
    };
    if meta.len() > MAX_SCENARIO_BYTES {
        return Err(too_big(meta.len()));
    }
    let file = std::fs::File::open(path).map_err(|e| io(e.to_string()))?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(MAX_SCENARIO_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| io(e.to_string()))?;
    if bytes.len() as u64 > MAX_SCENARIO_BYTES {
        return Err(too_big(bytes.len() as u64));
    }
    String::from_utf8(bytes).map_err(|e| {
        io(format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ))
    })
}

fn file_kind(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if meta.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}
