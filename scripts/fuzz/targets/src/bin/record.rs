//! A sweep's record file (JSON), and the tables built from it.

use benchmark::tables::{Record, Tables};

fn main() {
    afl::fuzz!(|data: &[u8]| {
        if let Ok(record) = serde_json::from_slice::<Record>(data) {
            let methods = vec![record.method.clone()];
            let keys: Vec<_> = record.key().into_iter().collect();
            let tables = Tables::new(&[record], &methods, &keys);
            let _ = tables.to_markdown();
        }
    });
}
