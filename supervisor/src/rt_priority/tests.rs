use super::*;

/// Either the policy can be had and the thread is back to normal afterwards, or the
/// error names the flag and the way out.
#[test]
fn check_restores_the_normal_policy_or_explains_why_not() {
    match check(10) {
        // SAFETY: querying the caller's policy has no preconditions.
        Ok(()) => assert_eq!(unsafe { libc::sched_getscheduler(0) }, libc::SCHED_OTHER),
        Err(e) => {
            let message = e.to_string();
            assert!(message.contains("--rt-priority 10") && message.contains("CAP_SYS_NICE"));
        }
    }
}
