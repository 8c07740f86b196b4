"""One module per rule file: files in, files out; the only code that reads and writes results."""
