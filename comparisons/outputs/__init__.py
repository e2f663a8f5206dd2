"""What a run writes for people: reports (HTML, Markdown, JSON, JUnit), plots, rerun recordings."""
