//! The connection loop (issue 19, item 5): a client that sends its headers a byte at a time is
//! cut off at the header-read timeout, and the connections open at once are capped, the
//! clients past the cap waiting until a slot frees. The server here has small limits (a
//! 300 ms timeout, 4 connections) so the tests wait a fraction of a second, not the real 5 s.

use std::time::{Duration, Instant};

use exofit::http::AppConfig;
use exofit::listen::ConnectionLimits;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

use crate::support::{TestApp, spawn_app_with};

const TIMEOUT: Duration = Duration::from_millis(300);

async fn small_limits() -> TestApp {
    spawn_app_with(AppConfig {
        connections: ConnectionLimits {
            header_read_timeout: TIMEOUT,
            max_connections: 4,
        },
        ..AppConfig::default()
    })
    .await
}

/// Reads until the server closes the connection (or 10 s pass); what it sent.
async fn until_closed(stream: &mut TcpStream) -> Vec<u8> {
    let mut received = Vec::new();
    let _ = tokio::time::timeout(Duration::from_secs(10), stream.read_to_end(&mut received)).await;
    received
}

#[tokio::test]
async fn a_client_sending_its_headers_a_byte_at_a_time_is_cut_off() {
    let app = small_limits().await;
    let mut slow = TcpStream::connect(app.address).await.unwrap();
    let started = Instant::now();
    slow.write_all(b"GET /healthz HTTP/1.1\r\n").await.unwrap();
    // A byte every 50 ms: each arrives well within any idle timeout, the whole never does.
    let mut cut_off = None;
    for _ in 0..200 {
        if slow.write_all(b"X").await.is_err() {
            cut_off = Some(started.elapsed());
            break;
        }
        let mut byte = [0u8; 1];
        match tokio::time::timeout(Duration::from_millis(50), slow.read(&mut byte)).await {
            Ok(Ok(0)) | Ok(Err(_)) => {
                cut_off = Some(started.elapsed());
                break;
            }
            _ => {}
        }
    }
    let cut_off = cut_off.expect("the slow client was never cut off (10 s)");
    assert!(
        cut_off >= TIMEOUT,
        "cut off after {cut_off:?}, before the timeout"
    );
    assert!(cut_off < 10 * TIMEOUT, "cut off only after {cut_off:?}");
    // A client that sends its request at once is served as ever.
    let ok = app.client.get(app.url("/healthz")).send().await.unwrap();
    assert_eq!(ok.status(), 200);
}

#[tokio::test]
async fn clients_past_the_connection_cap_wait_for_a_free_slot() {
    let app = small_limits().await;
    // Four silent connections take every slot.
    let started = Instant::now();
    let mut silent = Vec::new();
    for _ in 0..4 {
        silent.push(TcpStream::connect(app.address).await.unwrap());
    }
    // The fifth is accepted by the kernel, but the server reads it only once a slot frees:
    // when the silent ones are cut off at the header timeout.
    let mut fifth = TcpStream::connect(app.address).await.unwrap();
    fifth
        .write_all(b"GET /healthz HTTP/1.1\r\nHost: test\r\nConnection: close\r\n\r\n")
        .await
        .unwrap();
    let answer = until_closed(&mut fifth).await;
    let waited = started.elapsed();
    let answer = String::from_utf8_lossy(&answer);
    assert!(answer.starts_with("HTTP/1.1 200"), "{answer}");
    // Without the cap it would have been answered at once (a few milliseconds).
    assert!(
        waited >= TIMEOUT,
        "answered after {waited:?}, before a slot could free"
    );
    // By then the silent connections were closed by the server, without an answer.
    for mut connection in silent {
        let sent = until_closed(&mut connection).await;
        assert!(
            sent.is_empty() || sent.starts_with(b"HTTP/1.1 408"),
            "{sent:?}"
        );
    }
}
