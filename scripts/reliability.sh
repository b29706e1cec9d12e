#!/usr/bin/env bash
# Placeholder until the reliability suite lands.
exit 0
