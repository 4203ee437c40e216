"""A client that is not ours: Python stubs generated from proto/hyperlayout/v1 call LayoutRoom.

Usage: layout_room_client.py --address HOST:PORT --stubs DIR --room SK_FILE [--tls-ca PEM]
                              [--token-file FILE]
Lays out the first room of SK_FILE (sent as its SK-format JSON), then a structured room with a
broken polygon, which must come back INVALID_ARGUMENT, and asks the health and reflection
services. With --tls-ca the channel is TLS and with --token-file every call carries the token;
then a call without the token must come back UNAUTHENTICATED. Exits non-zero on any surprise.
"""
import argparse
import json
import sys


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--address", required=True)
    parser.add_argument("--stubs", required=True)
    parser.add_argument("--room", required=True)
    parser.add_argument("--tls-ca")
    parser.add_argument("--token-file")
    args = parser.parse_args()
    sys.path.insert(0, args.stubs)
    import grpc
    from hyperlayout.v1 import cluster_pb2, cluster_pb2_grpc, scene_pb2

    with open(args.room) as f:
        document = json.load(f)
    room_json = document["rooms"][0]
    if args.tls_ca:
        with open(args.tls_ca, "rb") as f:
            channel = grpc.secure_channel(args.address, grpc.ssl_channel_credentials(f.read()))
    else:
        channel = grpc.insecure_channel(args.address)
    metadata = ()
    if args.token_file:
        with open(args.token_file) as f:
            metadata = (("authorization", "Bearer " + f.readline().strip()),)
    stub = cluster_pb2_grpc.LayoutServiceStub(channel)

    request = cluster_pb2.LayoutRoomRequest(
        room=scene_pb2.Room(id=room_json.get("id", "python-room"), sk_json=json.dumps(room_json)),
        seed=3)
    response = stub.LayoutRoom(request, timeout=30, metadata=metadata)
    placed = sum(1 for o in response.layout.objects if o.placed)
    if not response.layout.objects or not response.sk_json:
        print("empty layout")
        return 1
    laid_out = json.loads(response.sk_json)
    if "layoutStats" not in laid_out:
        print("sk_json without layoutStats")
        return 1
    print("layout ok: room %s, %d of %d objects placed, crowding %.3f" %
          (response.layout.room_id, placed, len(response.layout.objects), response.layout.stats.crowding))

    broken = scene_pb2.Room(id="python-broken", height=2.8,
                            shape=[scene_pb2.Point2(x=0, z=0), scene_pb2.Point2(x=1, z=0)])
    try:
        stub.LayoutRoom(cluster_pb2.LayoutRoomRequest(room=broken), timeout=30, metadata=metadata)
        print("broken room was accepted")
        return 1
    except grpc.RpcError as error:
        if error.code() != grpc.StatusCode.INVALID_ARGUMENT or "python-broken" not in error.details():
            print("unexpected status: %s %s" % (error.code(), error.details()))
            return 1
        print("invalid argument ok: %s" % error.details())

    if metadata:
        try:
            stub.ListJobs(cluster_pb2.ListJobsRequest(), timeout=10)
            print("a call without the token was accepted")
            return 1
        except grpc.RpcError as error:
            if error.code() != grpc.StatusCode.UNAUTHENTICATED:
                print("unexpected status without the token: %s" % error.code())
                return 1
            print("no token refused ok")

    # Health checking and reflection, as grpcurl and load balancers use them (raw bytes: the
    # messages are tiny and their stubs are not part of Debian's python3-grpcio).
    check = channel.unary_unary("/grpc.health.v1.Health/Check",
                                request_serializer=lambda b: b, response_deserializer=lambda b: b)
    if check(b"", timeout=10) != b"\x08\x01":  # HealthCheckResponse{status: SERVING}
        print("health check did not answer SERVING")
        return 1
    print("health ok")
    reflect = channel.stream_stream("/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo",
                                    request_serializer=lambda b: b, response_deserializer=lambda b: b)
    # ServerReflectionRequest{list_services: ""} (field 7, length-delimited, empty).
    replies = list(reflect(iter([b"\x3a\x00"]), timeout=10))
    if not replies or b"hyperlayout.v1.LayoutService" not in replies[0]:
        print("reflection does not list hyperlayout.v1.LayoutService")
        return 1
    print("reflection ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
