//! The fits' bounded pool: a fit is CPU work (tens of milliseconds to seconds), so it runs on
//! tokio's blocking threads, never on the async runtime, and at most `workers` at a time (one
//! per core by default). Up to `queue` more wait for a worker; beyond that [`FitPool::run`]
//! answers [`PoolError::Full`] at once (the handler's 503 with `Retry-After`), so a burst of
//! fits never stalls the server: reads keep their runtime threads and database connections.
//!
//! Each fit gets a [`FitControl`]: its deadline (the request's time limit, counted from when
//! it starts running) and a cancellation flag that a guard sets when the caller's future is
//! dropped (the client went away, or the request's time limit cut it), so an abandoned fit
//! stops at its next check instead of holding a worker to the end.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use kinematics::fit::FitControl;
use tokio::sync::Semaphore;

/// The pool: `workers` running permits and `workers + queue` admission permits.
#[derive(Debug, Clone)]
pub struct FitPool {
    /// Held from admission to the end of the fit: running or waiting.
    admitted: Arc<Semaphore>,
    /// Held while the fit runs.
    running: Arc<Semaphore>,
}

#[derive(Debug, thiserror::Error)]
pub enum PoolError {
    /// Every worker is busy and the waiting queue is full.
    #[error("every fit worker is busy and the queue is full")]
    Full,
    /// The fit panicked (a fault of ours) or the pool was closed.
    #[error("the fit failed to run: {0}")]
    Failed(String),
}

impl FitPool {
    /// At most `workers` fits at a time (at least 1), and `queue` more waiting.
    pub fn new(workers: usize, queue: usize) -> FitPool {
        let workers = workers.max(1);
        FitPool {
            admitted: Arc::new(Semaphore::new(workers + queue)),
            running: Arc::new(Semaphore::new(workers)),
        }
    }

    /// Runs `job` on a blocking thread once a worker is free, with a control whose deadline is
    /// `time_limit` from the start of the run. Refuses at once when the queue is full.
    /// Dropping the returned future cancels the fit (the job sees the flag through its control).
    pub async fn run<T: Send + 'static>(
        &self,
        time_limit: Duration,
        job: impl FnOnce(&FitControl) -> T + Send + 'static,
    ) -> Result<T, PoolError> {
        let admitted = self
            .admitted
            .clone()
            .try_acquire_owned()
            .map_err(|_| PoolError::Full)?;
        let running = self
            .running
            .clone()
            .acquire_owned()
            .await
            .map_err(|e| PoolError::Failed(e.to_string()))?;
        let cancel = Arc::new(AtomicBool::new(false));
        let _guard = CancelOnDrop(cancel.clone());
        let task = tokio::task::spawn_blocking(move || {
            // Released when the fit ends, not when the caller stops waiting for it.
            let _permits = (admitted, running);
            let control = FitControl {
                cancel: Some(cancel),
                ..FitControl::with_time_limit(time_limit)
            };
            job(&control)
        });
        task.await.map_err(|e| PoolError::Failed(e.to_string()))
    }
}

/// Sets the flag when dropped: the fit's caller stopped waiting.
struct CancelOnDrop(Arc<AtomicBool>);

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::mpsc;

    #[tokio::test]
    async fn a_full_queue_refuses_at_once_and_a_dropped_caller_cancels_its_fit() {
        let pool = FitPool::new(1, 0);
        let (started_tx, started_rx) = mpsc::channel();
        let (flag_tx, flag_rx) = mpsc::channel();
        // The one worker runs a job that waits until its control says stop.
        let first = {
            let pool = pool.clone();
            tokio::spawn(async move {
                pool.run(Duration::from_secs(3600), move |control| {
                    started_tx.send(()).unwrap();
                    while control.should_stop().is_none() {
                        std::thread::sleep(Duration::from_millis(1));
                    }
                    flag_tx.send(control.should_stop()).unwrap();
                })
                .await
            })
        };
        tokio::task::spawn_blocking(move || started_rx.recv().unwrap())
            .await
            .unwrap();
        assert!(matches!(
            pool.run(Duration::from_secs(1), |_| ()).await,
            Err(PoolError::Full)
        ));
        first.abort();
        let reason = tokio::task::spawn_blocking(move || flag_rx.recv().unwrap())
            .await
            .unwrap();
        assert_eq!(reason, Some(kinematics::fit::StopReason::Cancelled));
        // The worker is free again once the cancelled job has returned.
        let mut attempts = 0;
        loop {
            match pool.run(Duration::from_secs(1), |_| 7).await {
                Ok(v) => break assert_eq!(v, 7),
                Err(PoolError::Full) if attempts < 1000 => {
                    attempts += 1;
                    tokio::time::sleep(Duration::from_millis(5)).await;
                }
                Err(e) => panic!("{e}"),
            }
        }
    }
}
