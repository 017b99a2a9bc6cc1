"""NetworkTables 4 in and out."""
