"""What the Python process tests share: waiting for a condition with a bounded time."""

import time


def wait_for(predicate, timeout, what, interval=0.2):
    """predicate()'s first true value within `timeout` seconds, else AssertionError naming `what`."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(interval)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")
