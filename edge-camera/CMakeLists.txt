# edge-camera
