# expect: input_two_writers.yaml:15:
# expect: input sink.in already has a writer (a.out, connected at
# expect: input_two_writers.yaml:14:
# expect: an input takes exactly one writer
osprey: 1
nodes:
  - name: a
    plugin: mock_source
  - name: b
    plugin: mock_source
  - name: sink
    plugin: mock_sink
connections:
  - {from: a.out, to: sink.in}
  - {from: b.out, to: sink.in}
