//! The URLs to print for a bound address, including the LAN ones a phone can open.

use std::net::{IpAddr, Ipv4Addr, SocketAddr};

/// The URLs at which a server bound to `addr` can be opened.
///
/// For an unspecified host (`0.0.0.0`, `::`) that is `http://127.0.0.1:PORT/` followed
/// by [`lan_urls`]; for any other host, the one URL of that host.
#[must_use]
pub fn urls_for(addr: SocketAddr) -> Vec<String> {
    if addr.ip().is_unspecified() {
        let loopback = SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), addr.port());
        std::iter::once(url(loopback))
            .chain(lan_urls(addr.port()))
            .collect()
    } else {
        vec![url(addr)]
    }
}

/// `http://ADDRESS:PORT/` for each IPv4 address of this machine's network interfaces.
///
/// Loopback and link-local addresses are left out (a phone cannot reach them); IPv6
/// too, as nobody types one into a phone. Private ranges (a home or campus Wi-Fi)
/// come first. Empty when the interfaces cannot be listed.
#[must_use]
pub fn lan_urls(port: u16) -> Vec<String> {
    let mut addresses: Vec<Ipv4Addr> = if_addrs::get_if_addrs()
        .unwrap_or_default()
        .into_iter()
        .filter_map(|interface| match interface.ip() {
            IpAddr::V4(v4) if !v4.is_loopback() && !v4.is_link_local() => Some(v4),
            _ => None,
        })
        .collect();
    addresses.sort_by_key(|v4| (!v4.is_private(), *v4));
    addresses.dedup();
    addresses
        .into_iter()
        .map(|v4| url(SocketAddr::new(IpAddr::V4(v4), port)))
        .collect()
}

/// `SocketAddr`'s display already brackets IPv6 (`[::1]:8080`), as URLs need.
fn url(addr: SocketAddr) -> String {
    format!("http://{addr}/")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_specific_host_has_one_url() {
        let addr: SocketAddr = "127.0.0.1:8080".parse().unwrap();
        assert_eq!(urls_for(addr), ["http://127.0.0.1:8080/"]);
        let v6: SocketAddr = "[::1]:9000".parse().unwrap();
        assert_eq!(urls_for(v6), ["http://[::1]:9000/"]);
    }

    #[test]
    fn an_unspecified_host_lists_loopback_first_and_no_loopback_after() {
        let urls = urls_for("0.0.0.0:8080".parse().unwrap());
        assert_eq!(urls[0], "http://127.0.0.1:8080/");
        assert!(urls[1..].iter().all(|u| !u.starts_with("http://127.")));
        assert!(urls.iter().all(|u| u.ends_with(":8080/")));
    }
}
