"""Pages and figures of impact: the numbers of impact.analysis turned into what people look at."""
