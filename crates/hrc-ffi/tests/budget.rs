//! `hrc_memory_budget` is the library's budget (`hrc::memory_budget`, what `hrc info` prints): in
//! this process, and in a child process run under `HRC_MEMORY_BUDGET` (the environment is set for
//! the child only: a test process's own environment is shared by its threads).

use std::ffi::CStr;
use std::process::Command;

use hrc_ffi::*;

/// The child's half: set by the parent for the re-run of this test binary.
const CHILD: &str = "HRC_FFI_BUDGET_CHILD";

fn call() -> (HrcStatus, HrcMemoryBudget) {
    let mut b = HrcMemoryBudget::default();
    // SAFETY: a writable struct with its size set.
    let st = unsafe { hrc_memory_budget(&mut b) };
    (st, b)
}

fn name(b: &HrcMemoryBudget) -> String {
    assert!(!b.limit_name.is_null());
    // SAFETY: a static NUL-terminated string of the library.
    unsafe { CStr::from_ptr(b.limit_name) }
        .to_str()
        .unwrap()
        .to_string()
}

fn last_error() -> String {
    // SAFETY: the library's thread-local message.
    unsafe { CStr::from_ptr(hrc_last_error()) }
        .to_string_lossy()
        .into_owned()
}

#[test]
fn the_budget_is_the_librarys() {
    let (st, b) = call();
    assert_eq!(st, HrcStatus::Ok, "{}", last_error());
    let lib = hrc::memory_budget().unwrap();
    assert_eq!(name(&b), lib.winner.kind.name());
    assert_eq!(b.limit, limit_code(lib.winner.kind));
    assert_eq!(b.limit_bytes, lib.winner.limit_bytes);
    match lib.winner.kind {
        // What an rlimit leaves depends on what the process maps at the moment of the call.
        hrc::MemoryLimitKind::RlimitAs | hrc::MemoryLimitKind::RlimitData => {
            assert!(b.bytes.abs_diff(lib.bytes) < 64 << 20, "{b:?} vs {lib:?}")
        }
        _ => assert_eq!(b.bytes, lib.bytes),
    }
    assert!(b.bytes > 0);
}

#[test]
fn every_limit_kind_has_its_code_and_the_librarys_name() {
    use hrc::MemoryLimitKind::*;
    let kinds = [CgroupV2, CgroupV1, RlimitAs, RlimitData, Physical, Override];
    for (i, k) in kinds.into_iter().enumerate() {
        assert_eq!(limit_code(k), i as i32 + 1);
        assert_eq!(limit_name(k).to_str().unwrap(), k.name());
    }
}

#[test]
fn a_wrong_struct_size_or_null_writes_nothing() {
    let mut b = HrcMemoryBudget {
        struct_size: 8,
        ..Default::default()
    };
    // SAFETY: a writable struct.
    let st = unsafe { hrc_memory_budget(&mut b) };
    assert_eq!(st, HrcStatus::ErrStructSize);
    assert!(
        last_error().contains("sizeof(HrcMemoryBudget)"),
        "{}",
        last_error()
    );
    assert_eq!((b.bytes, b.limit), (0, 0));
    // SAFETY: NULL is checked.
    let st = unsafe { hrc_memory_budget(std::ptr::null_mut()) };
    assert_eq!(st, HrcStatus::ErrNull);
    assert!(last_error().contains("`out`"), "{}", last_error());
}

/// The child's half of [`under_hrc_memory_budget_in_a_child_process`]: prints the call's result.
#[test]
fn child_prints_the_budget() {
    if std::env::var_os(CHILD).is_none() {
        return;
    }
    let (st, b) = call();
    let lib = match hrc::memory_budget() {
        Ok(l) => l.bytes.to_string(),
        Err(e) => e.to_string(),
    };
    println!(
        "CHILD status={st:?} bytes={} limit={} name={} lib={} error={}",
        b.bytes,
        b.limit,
        if b.limit_name.is_null() {
            String::new()
        } else {
            name(&b)
        },
        lib,
        if st == HrcStatus::Ok {
            String::new()
        } else {
            last_error()
        }
    );
}

fn child(budget: &str) -> String {
    let o = Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            &test_name("child_prints_the_budget"),
            "--nocapture",
        ])
        .env(CHILD, "1")
        .env("HRC_MEMORY_BUDGET", budget)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    out.lines()
        .find(|l| l.starts_with("CHILD "))
        .unwrap_or_else(|| panic!("no CHILD line in {out}"))
        .to_string()
}

#[test]
fn under_hrc_memory_budget_in_a_child_process() {
    let line = child("256M");
    let want = format!(
        "CHILD status=Ok bytes={} limit={HRC_MEMORY_LIMIT_OVERRIDE} name=HRC_MEMORY_BUDGET lib={} error=",
        256u64 << 20,
        256u64 << 20
    );
    assert_eq!(line, want);
    // A value that is not a size: the library's error, naming the variable.
    let line = child("lots");
    let rest = line
        .strip_prefix("CHILD status=ErrInvalidValue bytes=0 limit=0 name= lib=")
        .unwrap_or_else(|| panic!("{line}"));
    let (lib, ffi) = rest.split_once(" error=").unwrap();
    assert_eq!(lib, ffi);
    assert!(
        lib.contains("HRC_MEMORY_BUDGET") && lib.contains("lots"),
        "{lib}"
    );
}

/// The name the test harness gives test `f` of this file: `file::f` inside the crate's one test
/// binary (`tests/suite.rs`), `f` where the file is a binary of its own.
fn test_name(f: &str) -> String {
    match module_path!().split_once("::") {
        Some((_, m)) => format!("{m}::{f}"),
        None => f.to_string(),
    }
}
