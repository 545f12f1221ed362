//! The matcher contract's bad shapes: typed errors, never panics.

#![allow(clippy::unwrap_used)] // test helpers: a failure is a failed test

use lb_matching::{LbMatcher, LbParams};
use test_kit::contract::Disconnected;

#[test]
fn bad_shapes_are_errors() {
    for m in [
        LbMatcher::lb1(LbParams::default()).unwrap(),
        LbMatcher::lb2(LbParams::default()).unwrap(),
    ] {
        test_kit::contract::bad_shapes_are_errors(&m, Disconnected::Refused, 2, |_| {
            LbParams::default().points
        });
    }
}
