// Replaced by the local frame.
