//! [`Background`]: a [`Sink`] that hands each chunk to another thread, which writes it, so that
//! writing a run's files overlaps its integration.

use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;

use hdvib::simulate::{RepeatUnit, Sink};

/// Chunks in flight between the integration and the writer (4096 samples each): enough to
/// smooth the writer's pauses, a few MB at most.
const IN_FLIGHT: usize = 4;

/// What the writer thread is sent, in the order of the [`Sink`] calls.
enum Message {
    /// A chunk of samples, owned: `columns[j]` holds samples `start..` of channel `j`.
    Chunk {
        start: usize,
        columns: Vec<Vec<f64>>,
    },
    /// [`Sink::keep_unit`]'s unit (shared, not copied); the inner sink's answer comes back on
    /// `replies`.
    Unit(RepeatUnit),
    /// [`Sink::write_repeat`]'s arguments.
    Repeat {
        start: usize,
        first: usize,
        n: usize,
    },
}

/// Runs a sink on a thread of its own: [`Sink::write`] copies the chunk and sends it (waiting
/// while `IN_FLIGHT` (4) chunks are queued); the writer thread passes it on to the inner sink.
/// The first error of the inner sink is returned by the next `write` (so the run stops), or by
/// [`Background::finish`]. The samples written are the same, in the same order.
pub struct Background<S: Sink + Send + 'static> {
    sender: Option<SyncSender<Message>>,
    errors: Receiver<String>,
    /// The inner sink's answers to [`Sink::keep_unit`].
    replies: Receiver<bool>,
    handle: Option<JoinHandle<S>>,
}

impl<S: Sink + Send + 'static> Background<S> {
    /// Starts the writer thread with `sink`.
    pub fn new(mut sink: S) -> Self {
        let (sender, messages) = sync_channel::<Message>(IN_FLIGHT);
        let (report, errors) = sync_channel::<String>(1);
        let (reply, replies) = sync_channel::<bool>(1);
        let handle = std::thread::spawn(move || {
            for message in messages {
                let done = match message {
                    Message::Chunk { start, columns } => {
                        let columns: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
                        sink.write(start, &columns)
                    }
                    Message::Unit(unit) => sink.keep_unit(&unit).map(|kept| {
                        let _ = reply.send(kept);
                    }),
                    Message::Repeat { start, first, n } => sink.write_repeat(start, first, n),
                };
                if let Err(e) = done {
                    let _ = report.send(e);
                    // Drain without writing: the run stops at its next chunk.
                    break;
                }
            }
            sink
        });
        Background {
            sender: Some(sender),
            errors,
            replies,
            handle: Some(handle),
        }
    }

    /// Waits for every chunk to be written and returns the inner sink, or the first error.
    pub fn finish(mut self) -> Result<S, String> {
        self.sender = None;
        let sink = self.join();
        match self.errors.try_recv() {
            Ok(e) => Err(e),
            Err(_) => Ok(sink),
        }
    }

    fn join(&mut self) -> S {
        let handle = self.handle.take().expect("joined once");
        handle
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
    }
}

impl<S: Sink + Send + 'static> Background<S> {
    /// Sends `message` to the writer thread, or returns the error that stopped it.
    fn send(&mut self, message: Message) -> Result<(), String> {
        if let Ok(e) = self.errors.try_recv() {
            return Err(e);
        }
        let sent = self.sender.as_ref().map(|s| s.send(message));
        match sent {
            Some(Ok(())) => Ok(()),
            _ => Err(self.stopped()),
        }
    }

    /// The error that stopped the writer thread.
    fn stopped(&self) -> String {
        self.errors
            .recv()
            .unwrap_or_else(|_| "the writer thread stopped".to_string())
    }
}

impl<S: Sink + Send + 'static> Sink for Background<S> {
    fn write(&mut self, start: usize, columns: &[&[f64]]) -> Result<(), String> {
        self.send(Message::Chunk {
            start,
            columns: columns.iter().map(|c| c.to_vec()).collect(),
        })
    }

    /// Sends the unit (shared) to the inner sink and waits for its answer.
    fn keep_unit(&mut self, unit: &RepeatUnit) -> Result<bool, String> {
        self.send(Message::Unit(unit.clone()))?;
        self.replies.recv().map_err(|_| self.stopped())
    }

    fn write_repeat(&mut self, start: usize, first: usize, n: usize) -> Result<(), String> {
        self.send(Message::Repeat { start, first, n })
    }
}

impl<S: Sink + Send + 'static> Drop for Background<S> {
    fn drop(&mut self) {
        // Not finished (the run failed): stop the writer and wait for it, so that the files it
        // holds are closed before the caller removes them.
        self.sender = None;
        if self.handle.is_some() {
            let _ = self.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Default)]
    struct Collect {
        data: Vec<(usize, Vec<Vec<f64>>)>,
        fail_at: Option<usize>,
    }

    impl Sink for Collect {
        fn write(&mut self, start: usize, columns: &[&[f64]]) -> Result<(), String> {
            if self.fail_at == Some(start) {
                return Err(format!("disk full at {start}"));
            }
            self.data
                .push((start, columns.iter().map(|c| c.to_vec()).collect()));
            Ok(())
        }
    }

    #[test]
    fn chunks_arrive_in_order_and_unchanged() {
        let mut b = Background::new(Collect::default());
        for start in (0..40_000).step_by(4096) {
            let a: Vec<f64> = (start..start + 4096).map(|k| k as f64).collect();
            let c: Vec<f64> = a.iter().map(|v| -v).collect();
            b.write(start, &[&a, &c]).unwrap();
        }
        let sink = b.finish().unwrap();
        assert_eq!(sink.data.len(), 10);
        for (i, (start, columns)) in sink.data.iter().enumerate() {
            assert_eq!(*start, i * 4096);
            assert_eq!(columns[0][7], (start + 7) as f64);
            assert_eq!(columns[1][7], -((start + 7) as f64));
        }
    }

    #[test]
    fn the_inner_error_stops_the_run() {
        let mut b = Background::new(Collect {
            fail_at: Some(8192),
            ..Collect::default()
        });
        let x = vec![0.0; 4096];
        let mut first_error = None;
        for start in (0..100 * 4096).step_by(4096) {
            if let Err(e) = b.write(start, &[&x]) {
                first_error = Some((start, e));
                break;
            }
        }
        let (at, e) = first_error.expect("the error comes back");
        assert_eq!(e, "disk full at 8192");
        assert!(at > 8192 && at <= 8192 + (IN_FLIGHT + 2) * 4096, "{at}");
    }
}
