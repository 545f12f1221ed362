//! The matcher contract's bad shapes: typed errors, never panics.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use gmds::{GmdsMatcher, GmdsParams};
use test_kit::contract::Disconnected;

#[test]
fn bad_shapes_are_errors() {
    let m = GmdsMatcher::new(GmdsParams::default()).unwrap();
    test_kit::contract::bad_shapes_are_errors(&m, Disconnected::Refused, 2, |_| {
        GmdsParams::default().points
    });
}
