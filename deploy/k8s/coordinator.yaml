# The coordinator: a single replica with its journal and prior store on a persistent volume,
# serving TLS (client certificates required of workers) with tokens. Its secrets:
#   HL_CERT_NAMES=hyperlayout-coordinator scripts/dev-certs.sh certs   (or your own CA's files)
#   kubectl create secret generic hyperlayout-tls --from-file=certs/ca.pem \
#     --from-file=certs/server.pem --from-file=certs/server.key --from-file=certs/tokens
#   kubectl create secret generic hyperlayout-worker --from-file=certs/ca.pem \
#     --from-file=certs/worker.pem --from-file=certs/worker.key --from-file=certs/worker.token
# A renewed certificate in the secret is picked up without a restart (the files are watched).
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
                 "--store", "/data/priors",
                 "--tls-cert", "/etc/hyperlayout/tls/server.pem",
                 "--tls-key", "/etc/hyperlayout/tls/server.key",
                 "--tls-client-ca", "/etc/hyperlayout/tls/ca.pem",
                 "--tokens", "/etc/hyperlayout/tls/tokens"]
          ports: [{containerPort: 7070, name: grpc}]
          # The kubelet's gRPC probe speaks plaintext only: the port is probed as TCP.
          readinessProbe: {tcpSocket: {port: 7070}, periodSeconds: 5}
          livenessProbe: {tcpSocket: {port: 7070}, periodSeconds: 10}
          volumeMounts:
            - {name: data, mountPath: /data}
            - {name: tls, mountPath: /etc/hyperlayout/tls, readOnly: true}
          resources: {requests: {cpu: "1", memory: 1Gi}}
      volumes:
        - {name: tls, secret: {secretName: hyperlayout-tls, defaultMode: 0400}}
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
