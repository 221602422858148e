"""The runtime: fixed-rate loop, wire format, stations and links (issue 7, in progress)."""
