"""Time-domain engine: the ball on the racket's rigid body and identified modes, integrated through contact
(model, contact law, integration, state space, worker pool). Its comparison with the approximate method
and the time histories are analyses (:mod:`impact.analysis.compare_methods`, :mod:`impact.analysis.histories`)."""
