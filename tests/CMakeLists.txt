# tests/: multi-process tests (real processes on loopback, one DDS domain id each).
