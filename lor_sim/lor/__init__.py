"""Learning from demonstrations: the file format, experts, Methods 4.1.1-4.2.2, taxonomy."""
