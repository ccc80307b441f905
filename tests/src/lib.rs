//! Eddy's cross-crate integration tests live in `tests/tests/`; this crate
//! has no library API. Run them with `cargo test -p eddy-tests` (or the
//! whole workspace with `cargo test --workspace`).
