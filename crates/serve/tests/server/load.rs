//! Many clients at once, as a page fetching every coarse level in parallel does.

use std::thread;

use crate::support::{counting_bytes, get, TempSite};

/// One thread per request, all started before any is joined.
const CLIENTS: usize = 200;

#[test]
fn two_hundred_concurrent_requests_all_succeed() {
    let site = TempSite::new();
    let files: Vec<Vec<u8>> = (0..8).map(|i| counting_bytes(4096 + i * 997)).collect();
    for (i, bytes) in files.iter().enumerate() {
        site.write(&format!("lod/{i}.glb"), bytes);
    }
    let server = site.serve();
    let addr = server.local_addr();

    let clients: Vec<_> = (0..CLIENTS)
        .map(|n| {
            let file = n % files.len();
            thread::spawn(move || (file, get(addr, &format!("/lod/{file}.glb"), &[])))
        })
        .collect();
    let mut served = 0;
    for client in clients {
        let (file, reply) = client.join().expect("client thread");
        assert_eq!(reply.status, 200, "lod/{file}.glb");
        assert_eq!(reply.body, files[file], "lod/{file}.glb");
        served += 1;
    }
    assert_eq!(served, CLIENTS);
    server.shutdown().unwrap();
}
