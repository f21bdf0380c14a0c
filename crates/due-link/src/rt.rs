//! Real-time scheduling for the loops that keep deadlines (the drive loop,
//! the emulator), best effort.
//!
//! On Linux a thread may run under `SCHED_FIFO` when the process has
//! `CAP_SYS_NICE` (root has it); it then preempts every ordinary thread, so
//! a busy machine (a build on the other core) does not delay its wake-ups
//! by milliseconds. Without the privilege the request fails and the loop
//! runs at normal priority; callers report which. The `thread-priority`
//! crate does the system calls, so this crate stays free of `unsafe`.

use thread_priority::{
    set_thread_priority_and_policy, thread_native_id, thread_schedule_policy,
    NormalThreadSchedulePolicy, RealtimeThreadSchedulePolicy, ThreadPriority, ThreadPriorityValue,
    ThreadSchedulePolicy,
};

/// SCHED_FIFO priority of the drive loop (1..=99; 50 is the usual choice
/// for user real-time work, below the kernel's threaded interrupts).
pub const DRIVE_PRIORITY: u8 = 50;
/// SCHED_FIFO priority of the emulator thread.
pub const EMULATOR_PRIORITY: u8 = 50;

/// While alive, the current thread runs under `SCHED_FIFO`; dropping it
/// returns the thread to its previous normal policy.
#[derive(Debug)]
pub struct RealtimeGuard {
    previous: Option<NormalThreadSchedulePolicy>,
}

impl RealtimeGuard {
    /// Whether the real-time policy was granted.
    pub const fn granted(&self) -> bool {
        self.previous.is_some()
    }
}

/// Asks for `SCHED_FIFO` at `priority` for the current thread; the guard
/// says whether it was granted.
pub fn enter_realtime(priority: u8) -> RealtimeGuard {
    let previous = match thread_schedule_policy() {
        Ok(ThreadSchedulePolicy::Normal(p)) => p,
        // Already real-time (or unknown): leave it alone.
        _ => return RealtimeGuard { previous: None },
    };
    let Ok(value) = ThreadPriorityValue::try_from(priority.clamp(1, 99)) else {
        return RealtimeGuard { previous: None };
    };
    let ok = set_thread_priority_and_policy(
        thread_native_id(),
        ThreadPriority::Crossplatform(value),
        ThreadSchedulePolicy::Realtime(RealtimeThreadSchedulePolicy::Fifo),
    )
    .is_ok();
    RealtimeGuard {
        previous: ok.then_some(previous),
    }
}

impl Drop for RealtimeGuard {
    fn drop(&mut self) {
        if let Some(p) = self.previous {
            // Cross-platform 47 maps to niceness 0 on Linux, the default.
            if let Ok(v) = ThreadPriorityValue::try_from(47u8) {
                let _ = set_thread_priority_and_policy(
                    thread_native_id(),
                    ThreadPriority::Crossplatform(v),
                    ThreadSchedulePolicy::Normal(p),
                );
            }
        }
    }
}
