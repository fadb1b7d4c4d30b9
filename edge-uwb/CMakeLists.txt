# edge-uwb
