# torchrl.record.loggers.CSVLogger: one `step,value` file per scalar, <run dir>/csv/scalars/<name>.csv
backend: csv
