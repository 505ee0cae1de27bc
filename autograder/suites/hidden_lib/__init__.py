"""What hidden suites share: the grader's own answers. Never shipped, never seen by a worker."""
