# expect: summary_unknown_report.yaml:13:
# expect: summary 'sent' names unknown report 'pubished' of node 'src' (plugin 'mock_source') (did you mean 'published'?); its reports are 'published'
osprey: 1
duration: 1
nodes:
  - name: src
    plugin: mock_source
  - name: sink
    plugin: mock_sink
connections:
  - {from: src.out, to: sink.in}
summary:
  sent: src.pubished
