# The coordinator: a single replica with its journal and prior store on a persistent volume.
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: hyperlayout-coordinator
spec:
  serviceName: hyperlayout-coordinator
  replicas: 1
  selector: {matchLabels: {app: hyperlayout-coordinator}}
  template:
    metadata: {labels: {app: hyperlayout-coordinator}}
    spec:
      containers:
        - name: coordinator
          image: hyperlayout:latest
          args: ["coordinator", "--listen", "0.0.0.0:7070", "--state", "/data/state",
                 "--store", "/data/priors"]
          ports: [{containerPort: 7070, name: grpc}]
          readinessProbe: {grpc: {port: 7070}, periodSeconds: 5}
          livenessProbe: {grpc: {port: 7070}, periodSeconds: 10}
          volumeMounts: [{name: data, mountPath: /data}]
          resources: {requests: {cpu: "1", memory: 1Gi}}
  volumeClaimTemplates:
    - metadata: {name: data}
      spec:
        accessModes: [ReadWriteOnce]
        resources: {requests: {storage: 10Gi}}
---
apiVersion: v1
kind: Service
metadata:
  name: hyperlayout-coordinator
spec:
  selector: {app: hyperlayout-coordinator}
  ports: [{name: grpc, port: 7070, targetPort: 7070}]
