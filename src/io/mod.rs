//! Files: design and model files in, atomic outputs, CSV tables and VTK (ParaView) series out.
pub mod atomic;
pub mod csv;
pub mod design_file;
pub mod lock;
pub mod run_files;
pub mod vtk;

/// 64-bit FNV-1a of `bytes`, as hex (stable across Rust versions, unlike `DefaultHasher`): the
/// identity of an input file or a plan.
pub fn fingerprint(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}
