"""Robot model files shipped with drake-cable (one folder per robot); see README.md here."""
