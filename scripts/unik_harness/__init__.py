"""unik_harness: what scripts/field_test, scripts/demo and the Python tests
share. lcm_logs reads LCM logs (durable logs, team logs) through the types
the build generates with `lcm-gen --python` from lcmtypes/ (a type change
shows as a version or fingerprint error, never as misread bytes)."""
