//! `hrc_memory_budget`: the memory budget of the calling process, as `hrc info` reports it (the
//! library's `hrc_io::read_memory_budget`: the smallest of the cgroup limit, `RLIMIT_AS`, `RLIMIT_DATA` and
//! half the physical memory, or `HRC_MEMORY_BUDGET` when set), so that a C caller sizes its own
//! requests against the same number.

use std::ffi::{c_char, CStr};

use hrc_io::MemoryLimitKind;

use crate::{guard, non_null, Failure, HrcStatus};

/// The budget was set by a cgroup v2 `memory.max` (of the process's cgroup or an ancestor).
pub const HRC_MEMORY_LIMIT_CGROUP_V2: i32 = 1;
/// The budget was set by a cgroup v1 `memory.limit_in_bytes`.
pub const HRC_MEMORY_LIMIT_CGROUP_V1: i32 = 2;
/// The budget was set by `RLIMIT_AS` (`ulimit -v`), less what the process already maps.
pub const HRC_MEMORY_LIMIT_RLIMIT_AS: i32 = 3;
/// The budget was set by `RLIMIT_DATA` (`ulimit -d`), less the process's data segment.
pub const HRC_MEMORY_LIMIT_RLIMIT_DATA: i32 = 4;
/// The budget is half of the physical memory (`MemTotal`).
pub const HRC_MEMORY_LIMIT_PHYSICAL: i32 = 5;
/// The budget was set by the environment variable `HRC_MEMORY_BUDGET`.
pub const HRC_MEMORY_LIMIT_OVERRIDE: i32 = 6;

/// The memory budget of the process. The caller sets `struct_size` to `sizeof(HrcMemoryBudget)`
/// before `hrc_memory_budget`; the library refuses another size with `HRC_STATUS_ERR_STRUCT_SIZE`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HrcMemoryBudget {
    /// `sizeof(HrcMemoryBudget)` as the caller was compiled (set by the caller, checked by hrc).
    pub struct_size: usize,
    /// The budget, bytes.
    pub bytes: u64,
    /// The limit the budget comes from, as set (bytes; `MemTotal` for the physical memory).
    pub limit_bytes: u64,
    /// Which limit won: one of `HRC_MEMORY_LIMIT_*`.
    pub limit: i32,
    /// That limit's name (`"cgroup memory.max"`, `"RLIMIT_AS (ulimit -v)"`, …, as `hrc info`
    /// prints it): a static NUL-terminated string owned by hrc, never freed.
    pub limit_name: *const c_char,
}

impl Default for HrcMemoryBudget {
    /// Zeros and a NULL name, with `struct_size` set (what a Rust caller passes).
    fn default() -> Self {
        Self {
            struct_size: std::mem::size_of::<Self>(),
            bytes: 0,
            limit_bytes: 0,
            limit: 0,
            limit_name: std::ptr::null(),
        }
    }
}

/// The `HRC_MEMORY_LIMIT_*` code of a limit kind.
pub fn limit_code(kind: MemoryLimitKind) -> i32 {
    match kind {
        MemoryLimitKind::CgroupV2 => HRC_MEMORY_LIMIT_CGROUP_V2,
        MemoryLimitKind::CgroupV1 => HRC_MEMORY_LIMIT_CGROUP_V1,
        MemoryLimitKind::RlimitAs => HRC_MEMORY_LIMIT_RLIMIT_AS,
        MemoryLimitKind::RlimitData => HRC_MEMORY_LIMIT_RLIMIT_DATA,
        MemoryLimitKind::Physical => HRC_MEMORY_LIMIT_PHYSICAL,
        MemoryLimitKind::Override => HRC_MEMORY_LIMIT_OVERRIDE,
    }
}

/// The name of a limit kind as a static C string: the library's `MemoryLimitKind::name`.
pub fn limit_name(kind: MemoryLimitKind) -> &'static CStr {
    match kind {
        MemoryLimitKind::CgroupV2 => c"cgroup memory.max",
        MemoryLimitKind::CgroupV1 => c"cgroup memory.limit_in_bytes",
        MemoryLimitKind::RlimitAs => c"RLIMIT_AS (ulimit -v)",
        MemoryLimitKind::RlimitData => c"RLIMIT_DATA (ulimit -d)",
        MemoryLimitKind::Physical => c"half the physical memory",
        MemoryLimitKind::Override => c"HRC_MEMORY_BUDGET",
    }
}

/// Writes the process's memory budget to `*out`, whose `struct_size` the caller has set to
/// `sizeof(HrcMemoryBudget)`: the number `hrc info` prints, from the same library call. Reads files
/// under `/proc` and `/sys/fs/cgroup` (allocates; not for the real-time loop).
///
/// Errors: `ERR_NULL`, `ERR_STRUCT_SIZE` (another size: nothing written), `ERR_INVALID_VALUE`
/// (`HRC_MEMORY_BUDGET` is set to something that is not a size; the message names it).
///
/// # Safety
/// `out` is NULL or points to a writable `HrcMemoryBudget` whose `struct_size` is set.
#[no_mangle]
pub unsafe extern "C" fn hrc_memory_budget(out: *mut HrcMemoryBudget) -> HrcStatus {
    guard(|| {
        non_null(out, "out")?;
        // SAFETY: `out` is non-NULL and, by contract, starts with its `size_t struct_size` (the
        // first field of every version of the struct); only that field is read before the check.
        let size = unsafe { std::ptr::read(out.cast::<usize>()) };
        let want = std::mem::size_of::<HrcMemoryBudget>();
        if size != want {
            return Err(Failure::new(
                HrcStatus::ErrStructSize,
                format!("`out->struct_size` = {size}: expected sizeof(HrcMemoryBudget) = {want}"),
            ));
        }
        let b = hrc_io::read_memory_budget()
            .map_err(|e| Failure::new(HrcStatus::ErrInvalidValue, e.to_string()))?;
        let kind = b.winner.kind;
        // SAFETY: `out` is non-NULL and writable by contract.
        unsafe {
            *out = HrcMemoryBudget {
                struct_size: want,
                bytes: b.bytes,
                limit_bytes: b.winner.limit_bytes,
                limit: limit_code(kind),
                limit_name: limit_name(kind).as_ptr(),
            }
        };
        Ok(HrcStatus::Ok)
    })
}
