"""Object region masks for LMSC: ``depth`` (support-plane removal, CPU default) and ``sam``
(segment_anything prompted automatically from the depth object)."""
