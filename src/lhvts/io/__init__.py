"""Output: result files (history, summary, events; written atomically), GeoJSON/KML exports and
the generated mission-file reference page. Nothing here integrates a flight. Mission files are
read by :mod:`lhvts.input` (``lhvts.io.mission`` re-exports its public names)."""
