# fusion-server
