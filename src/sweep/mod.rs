//! Parametric sweeps: plans of points ([`plan`]), run in parallel into resumable output
//! directories, whole or as one shard of a cluster job array ([`run`]), and merged back
//! ([`merge`]).
pub mod merge;
pub mod plan;
pub mod run;
