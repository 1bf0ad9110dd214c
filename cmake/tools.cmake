# Command-line tools built on unik_core.
