"""Live views of a running scenario (``awd run --foxglove``): the recording's messages served
to a viewer as the bag takes them."""
