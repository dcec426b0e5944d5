//! Accepting connections: the service's own loop over the listener, because `axum::serve` can
//! neither time out a client that sends its headers slowly nor cap how many connections are
//! open. A penetration test held 2,000 half-sent requests open for its whole 30 s probe,
//! each sending a byte a second (issue 19).
//!
//! - A connection whose request headers are not all in within [`HEADER_READ_TIMEOUT`] is
//!   closed (hyper's HTTP/1 header-read timer, which also runs while a kept-alive connection
//!   waits for its next request).
//! - At most [`MAX_CONNECTIONS`] are open at once: past that the loop stops accepting, and
//!   new clients wait in the kernel's backlog until one closes (so slow clients cannot take
//!   every slot for longer than the header timeout).
//! - Shutdown stops accepting, lets requests in flight finish, and closes idle connections.
//!
//! The figures are in `docs/service.md` (Limits).

use std::future::Future;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use axum::Router;
use axum::extract::ConnectInfo;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::server::graceful::GracefulShutdown;
use hyper_util::service::TowerToHyperService;
use tokio::net::TcpListener;
use tokio::sync::Semaphore;
use tower::ServiceExt;

/// How long a client may take to send a request's headers (a browser or a clinic's software
/// sends them in one packet; a few seconds allow a slow mobile link).
pub const HEADER_READ_TIMEOUT: Duration = Duration::from_secs(5);

/// The loop's limits: [`HEADER_READ_TIMEOUT`] and [`MAX_CONNECTIONS`] unless a test makes
/// them small.
#[derive(Debug, Clone, Copy)]
pub struct ConnectionLimits {
    pub header_read_timeout: Duration,
    pub max_connections: usize,
}

impl Default for ConnectionLimits {
    fn default() -> Self {
        ConnectionLimits {
            header_read_timeout: HEADER_READ_TIMEOUT,
            max_connections: MAX_CONNECTIONS,
        }
    }
}
/// Open connections at most. Each holds a file descriptor, a task and its buffers (tens of
/// KiB): 512 stay inside the soft limit of 1,024 open files that many systems give a
/// process, with room for the database and the page's files, and far above what a clinic's
/// browsers and integrations open.
pub const MAX_CONNECTIONS: usize = 512;
/// How long shutdown waits for requests in flight before it closes what is left.
const DRAIN: Duration = Duration::from_secs(30);

/// Serves `router` on `listener` until `shutdown` completes. Each request carries the
/// client's address (`ConnectInfo`), as `axum::serve` gives it.
pub async fn serve_connections(
    listener: TcpListener,
    router: Router,
    limits: ConnectionLimits,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    let slots = Arc::new(Semaphore::new(limits.max_connections));
    let graceful = GracefulShutdown::new();
    let mut http = hyper::server::conn::http1::Builder::new();
    http.timer(TokioTimer::new())
        .header_read_timeout(limits.header_read_timeout);
    tokio::pin!(shutdown);
    loop {
        // A slot first: when all are taken the loop waits here, not in `accept`.
        let slot = tokio::select! {
            slot = slots.clone().acquire_owned() => slot.expect("the semaphore is never closed"),
            () = &mut shutdown => break,
        };
        let (stream, peer) = tokio::select! {
            accepted = listener.accept() => match accepted {
                Ok(accepted) => accepted,
                // A connection that failed between the kernel and us (reset, out of file
                // descriptors): log it and go on, as `axum::serve` does, after a pause that
                // keeps a descriptor shortage from spinning.
                Err(error) => {
                    tracing::warn!(%error, "accept failed");
                    tokio::time::sleep(Duration::from_millis(50)).await;
                    continue;
                }
            },
            () = &mut shutdown => break,
        };
        let service = TowerToHyperService::new(router.clone().map_request(
            move |mut request: axum::extract::Request<hyper::body::Incoming>| {
                request
                    .extensions_mut()
                    .insert(ConnectInfo::<SocketAddr>(peer));
                request.map(axum::body::Body::new)
            },
        ));
        let connection = http.serve_connection(TokioIo::new(stream), service);
        let connection = graceful.watch(connection);
        tokio::spawn(async move {
            // A closed or timed-out connection is the client's business, not an error of ours.
            if let Err(error) = connection.await {
                tracing::debug!(%error, %peer, "connection ended");
            }
            drop(slot);
        });
    }
    drop(listener);
    if tokio::time::timeout(DRAIN, graceful.shutdown())
        .await
        .is_err()
    {
        tracing::warn!("requests still running after {DRAIN:?}: closing them");
    }
    Ok(())
}
