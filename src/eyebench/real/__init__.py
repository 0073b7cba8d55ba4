"""Real data recorded by others: loaders and the leave-out protocols that run the paper's
methods on them (issue 11). The data sets ship inside the package (``eyebench/data/``)."""
