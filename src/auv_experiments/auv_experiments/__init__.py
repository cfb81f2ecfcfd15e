"""auv_experiments: the offline closed loop, suites, tuning, training, studies, report and figures."""
