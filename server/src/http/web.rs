//! The page's files (`--web`), served at `/` by tower-http's `ServeDir`, behind two checks
//! it does not make (issue 19, items 6 and 11):
//! - a path that starts with `//` is 404: `ServeDir` would answer `GET //js` with
//!   `307 Location: //js/`, which a browser reads as another host (an open redirect);
//! - a file whose real path (every symlink resolved) lies outside the folder is 404, so a
//!   link placed in `web/` cannot publish the rest of the disk.
//!
//! Everything else (`..` refused, `index.html` for a folder, content types, ranges) is
//! `ServeDir`'s.

use std::convert::Infallible;
use std::path::{Path, PathBuf};

use axum::extract::Request;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use tower::ServiceExt;
use tower_http::services::ServeDir;

/// The service for the router's fallback: the folder's files, checked as above.
pub fn files(
    dir: PathBuf,
) -> impl tower::Service<
    Request,
    Response = Response,
    Error = Infallible,
    Future = impl Future<Output = Result<Response, Infallible>> + Send,
> + Clone
+ Send
+ 'static {
    let serve_dir = ServeDir::new(&dir);
    // Resolved once, not per request: the folder's own real path.
    let root = dir.canonicalize().ok();
    tower::service_fn(move |request: Request| {
        let (serve_dir, dir, root) = (serve_dir.clone(), dir.clone(), root.clone());
        async move {
            if !may_serve(&dir, root.as_deref(), request.uri().path()) {
                return Ok(StatusCode::NOT_FOUND.into_response());
            }
            let answer = serve_dir.oneshot(request).await;
            Ok(match answer {
                Ok(answer) => answer.map(axum::body::Body::new),
                Err(never) => match never {},
            })
        }
    })
}

/// Whether `path` may be handed to `ServeDir`: not `//...`, and not a file that resolves
/// outside `dir` (whose real path is `root`; `None` when the folder is missing, and then
/// `ServeDir` has nothing to serve). A path that names nothing is handed on (it is
/// `ServeDir`'s 404).
fn may_serve(dir: &Path, root: Option<&Path>, path: &str) -> bool {
    if path.starts_with("//") {
        return false;
    }
    let Ok(decoded) = percent_encoding::percent_decode_str(path).decode_utf8() else {
        // Not UTF-8: ServeDir refuses it as well.
        return true;
    };
    let Some(root) = root else {
        return true;
    };
    let mut file = dir.join(decoded.trim_start_matches('/'));
    if file.is_dir() {
        file.push("index.html");
    }
    match file.canonicalize() {
        Ok(real) => real.starts_with(root),
        Err(_) => true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn double_slashes_and_links_out_of_the_folder_are_refused() {
        let outside = tempfile::tempdir().unwrap();
        std::fs::write(outside.path().join("secret.txt"), "not for the web").unwrap();
        let web = tempfile::tempdir().unwrap();
        std::fs::write(web.path().join("index.html"), "<!doctype html>").unwrap();
        std::fs::create_dir(web.path().join("js")).unwrap();
        std::os::unix::fs::symlink(
            outside.path().join("secret.txt"),
            web.path().join("leak.txt"),
        )
        .unwrap();
        std::os::unix::fs::symlink(outside.path(), web.path().join("elsewhere")).unwrap();
        let (dir, root) = (web.path(), web.path().canonicalize().unwrap());
        let allowed = |path| may_serve(dir, Some(&root), path);
        assert!(allowed("/index.html"));
        assert!(allowed("/"));
        assert!(allowed("/js"));
        assert!(allowed("/no-such-file"));
        assert!(!allowed("//js"));
        assert!(!allowed("//evil.example/x"));
        assert!(!allowed("/leak.txt"));
        assert!(!allowed("/elsewhere/secret.txt"));
        assert!(!allowed("/%6Ceak.txt"));
    }
}
