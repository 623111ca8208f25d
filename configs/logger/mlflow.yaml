# MLflow through torchrl.record.loggers.MLFlowLogger (pip install -e ".[mlflow]"). tracking_uri null: a local
# SQLite store <run dir>/mlflow.db (MLflow 3.10+ has no plain file store), browse it with
#   mlflow ui --backend-store-uri sqlite:///<run dir>/mlflow.db
backend: mlflow
experiment: uavmarl
tracking_uri: null
