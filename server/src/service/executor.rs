//! The one executor for CPU work: fits, imports and analyses, sweeps, password hashes. Such
//! work runs on tokio's blocking threads, never on the async runtime, each kind in its own
//! [`Lane`] with at most so many running at once (one per core by default), so a burst of it
//! never stalls the server: reads keep their runtime threads and database connections.
//!
//! - A lane with a queue bound ([`Lane::bounded`], fits) refuses at once with
//!   [`ExecutorError::Full`] when every worker is busy and the queue is full (the API's 503
//!   with `Retry-After`); one without ([`Lane::waiting`]) makes the caller wait for a worker.
//! - Every job gets a [`Control`]: its deadline (counted from when it starts running) and a
//!   cancellation flag that a guard sets when the caller's future is dropped (the client went
//!   away, or the request's time limit cut it), so a job that checks its control stops at its
//!   next check instead of holding a worker to the end: a fit within a generation, an
//!   upload's import and analysis between their stages (`gait::import_until`). A blocking
//!   call cannot be interrupted from outside: a job that never checked would hold its worker
//!   to its end, and only its result would be dropped.
//! - [`Lane::run_until`] also bounds the wait for a worker and the run by a deadline: past
//!   it the caller gets [`ExecutorError::TimedOut`] at once (an upload's analysis under the
//!   request's time limit).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

pub use kinematics::fit::FitControl as Control;
use tokio::sync::Semaphore;
use tokio::time::Instant;

/// The lanes of the service's CPU work.
#[derive(Debug, Clone)]
pub struct Executor {
    /// Fits: `fit_workers` at a time, `fit_queue` more waiting, then refused.
    pub fits: Lane,
    /// Imports and analyses of uploads, sweeps and dynamics: one per core, the rest wait.
    pub analyses: Lane,
    /// Password hashes (argon2id, tens of milliseconds each): one per core, the rest wait.
    pub passwords: Lane,
}

impl Executor {
    /// Fits as configured; analyses and password hashes one per core.
    pub fn new(fit_workers: usize, fit_queue: usize) -> Executor {
        let cores = cores();
        Executor {
            fits: Lane::bounded(fit_workers, fit_queue),
            analyses: Lane::waiting(cores),
            passwords: Lane::waiting(cores),
        }
    }
}

/// The machine's cores (2 when it does not say): the default number of workers.
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(2, |n| n.get())
}

/// One kind of CPU work: `workers` running permits and, when bounded, `workers + queue`
/// admission permits.
#[derive(Debug, Clone)]
pub struct Lane {
    /// Held from admission to the end of the job, running or waiting; `None`: no bound.
    admitted: Option<Arc<Semaphore>>,
    /// Held while the job runs.
    running: Arc<Semaphore>,
}

#[derive(Debug, thiserror::Error)]
pub enum ExecutorError {
    /// Every worker is busy and the waiting queue is full.
    #[error("every worker is busy and the queue is full")]
    Full,
    /// The deadline of [`Lane::run_until`] passed before the job ended.
    #[error("the work did not end within its time limit")]
    TimedOut,
    /// The job panicked (a fault of ours) or the executor was closed.
    #[error("the work failed to run: {0}")]
    Failed(String),
}

impl Lane {
    /// At most `workers` jobs at a time (at least 1), and `queue` more waiting.
    pub fn bounded(workers: usize, queue: usize) -> Lane {
        let workers = workers.max(1);
        Lane {
            admitted: Some(Arc::new(Semaphore::new(workers + queue))),
            running: Arc::new(Semaphore::new(workers)),
        }
    }

    /// At most `workers` jobs at a time (at least 1); any number wait.
    pub fn waiting(workers: usize) -> Lane {
        Lane {
            admitted: None,
            running: Arc::new(Semaphore::new(workers.max(1))),
        }
    }

    /// Runs `job` on a blocking thread once a worker is free, with a control whose deadline is
    /// `time_limit` from the start of the run. A bounded lane refuses at once when its queue
    /// is full. Dropping the returned future cancels the job (it sees the flag through its
    /// control).
    pub async fn run<T: Send + 'static>(
        &self,
        time_limit: Duration,
        job: impl FnOnce(&Control) -> T + Send + 'static,
    ) -> Result<T, ExecutorError> {
        let admitted = match &self.admitted {
            Some(admitted) => Some(
                admitted
                    .clone()
                    .try_acquire_owned()
                    .map_err(|_| ExecutorError::Full)?,
            ),
            None => None,
        };
        let running = self
            .running
            .clone()
            .acquire_owned()
            .await
            .map_err(|e| ExecutorError::Failed(e.to_string()))?;
        let cancel = Arc::new(AtomicBool::new(false));
        let _guard = CancelOnDrop(cancel.clone());
        let task = tokio::task::spawn_blocking(move || {
            // Released when the job ends, not when the caller stops waiting for it.
            let _permits = (admitted, running);
            let control = Control {
                cancel: Some(cancel),
                ..Control::with_time_limit(time_limit)
            };
            job(&control)
        });
        task.await.map_err(|e| ExecutorError::Failed(e.to_string()))
    }

    /// [`Lane::run`] for a job that has no time limit and does not check its control.
    pub async fn run_to_end<T: Send + 'static>(
        &self,
        job: impl FnOnce() -> T + Send + 'static,
    ) -> Result<T, ExecutorError> {
        // No deadline: `FitControl::with_time_limit` reads an absurd limit as none.
        self.run(Duration::MAX, move |_| job()).await
    }

    /// [`Lane::run`], given up at `deadline` (waiting and running both count): past it the
    /// job is cancelled (see the module's comment for a job that cannot stop) and the caller
    /// gets [`ExecutorError::TimedOut`].
    pub async fn run_until<T: Send + 'static>(
        &self,
        deadline: Instant,
        job: impl FnOnce(&Control) -> T + Send + 'static,
    ) -> Result<T, ExecutorError> {
        let left = deadline.saturating_duration_since(Instant::now());
        tokio::time::timeout_at(deadline, self.run(left, job))
            .await
            .unwrap_or(Err(ExecutorError::TimedOut))
    }
}

/// Sets the flag when dropped: the job's caller stopped waiting.
struct CancelOnDrop(Arc<AtomicBool>);

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kinematics::fit::StopReason;
    use std::sync::mpsc;

    /// Runs, on `lane`'s one worker, a job that waits until its control says stop and then
    /// sends the reason; returns the caller's task once the job has started.
    async fn hold(
        lane: &Lane,
        run: impl FnOnce(Lane, Box<dyn FnOnce(&Control) + Send>) -> tokio::task::JoinHandle<()>,
    ) -> (
        tokio::task::JoinHandle<()>,
        mpsc::Receiver<Option<StopReason>>,
    ) {
        let (started_tx, started_rx) = mpsc::channel();
        let (flag_tx, flag_rx) = mpsc::channel();
        let task = run(
            lane.clone(),
            Box::new(move |control: &Control| {
                started_tx.send(()).unwrap();
                while control.should_stop().is_none() {
                    std::thread::sleep(Duration::from_millis(1));
                }
                flag_tx.send(control.should_stop()).unwrap();
            }),
        );
        tokio::task::spawn_blocking(move || started_rx.recv().unwrap())
            .await
            .unwrap();
        (task, flag_rx)
    }

    async fn reason(rx: mpsc::Receiver<Option<StopReason>>) -> Option<StopReason> {
        tokio::task::spawn_blocking(move || rx.recv().unwrap())
            .await
            .unwrap()
    }

    #[tokio::test]
    async fn a_full_queue_refuses_at_once_and_a_dropped_caller_cancels_its_job() {
        let lane = Lane::bounded(1, 0);
        let (first, flag) = hold(&lane, |lane, job| {
            tokio::spawn(async move {
                let _ = lane.run(Duration::from_secs(3600), job).await;
            })
        })
        .await;
        assert!(matches!(
            lane.run(Duration::from_secs(1), |_| ()).await,
            Err(ExecutorError::Full)
        ));
        first.abort();
        assert_eq!(reason(flag).await, Some(StopReason::Cancelled));
        // The worker is free again once the cancelled job has returned.
        let mut attempts = 0;
        loop {
            match lane.run(Duration::from_secs(1), |_| 7).await {
                Ok(v) => break assert_eq!(v, 7),
                Err(ExecutorError::Full) if attempts < 1000 => {
                    attempts += 1;
                    tokio::task::yield_now().await;
                    tokio::time::sleep(Duration::from_millis(5)).await;
                }
                Err(e) => panic!("{e}"),
            }
        }
    }

    /// The deadline counts the wait for a worker too: with the one worker held, a job given a
    /// deadline gives up at it and is never run. Tokio's clock is paused and moved by hand:
    /// no wall-clock wait.
    #[tokio::test(start_paused = true)]
    async fn a_deadline_gives_up_the_wait_and_cancels_the_run() {
        let lane = Lane::waiting(1);
        let (first, flag) = hold(&lane, |lane, job| {
            tokio::spawn(async move {
                let deadline = Instant::now() + Duration::from_secs(30);
                assert!(matches!(
                    lane.run_until(deadline, job).await,
                    Err(ExecutorError::TimedOut)
                ));
            })
        })
        .await;
        let ran = Arc::new(AtomicBool::new(false));
        let waited = {
            let (lane, ran) = (lane.clone(), ran.clone());
            tokio::spawn(async move {
                lane.run_until(Instant::now() + Duration::from_secs(5), move |_| {
                    ran.store(true, Ordering::Relaxed)
                })
                .await
            })
        };
        tokio::task::yield_now().await;
        tokio::time::advance(Duration::from_secs(6)).await;
        assert!(matches!(
            waited.await.unwrap(),
            Err(ExecutorError::TimedOut)
        ));
        // The first job's deadline passes too: its caller gives up and its control says so.
        tokio::time::advance(Duration::from_secs(30)).await;
        first.await.unwrap();
        assert_eq!(reason(flag).await, Some(StopReason::Cancelled));
        assert!(!ran.load(Ordering::Relaxed));
    }
}
