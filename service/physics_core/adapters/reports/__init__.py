"""Report writers: files a person opens (HTML pages with their plots)."""
