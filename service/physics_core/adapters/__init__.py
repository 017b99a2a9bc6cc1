"""The edges: NetworkTables, recordings and wpimath conversions. The core never imports these."""
