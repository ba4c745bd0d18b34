# Parameters of the Foxglove live view, foxglove_node (`foxglove_node --help` tells what it
# serves): their defaults, written from the table in soilcomp_ros/pipeline/params.py (`python -m
# soilcomp_ros.pipeline.params foxglove`). Copy the file to serve on another port, or (with care:
# the view has no authentication) to other computers.
'/**/foxglove':
  ros__parameters:
    # address the Foxglove WebSocket server listens on (127.0.0.1: this computer only;
    #   0.0.0.0 lets every network in)
    server_address: 127.0.0.1
    # port of the Foxglove WebSocket server (0: any free port, named in /diagnostics)
    server_port: 8765
